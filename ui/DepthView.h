// One camera's depth image, colour-mapped (near = warm, far = cool) with a depth colour bar, the
// visible grasps' contacts drawn at their pixels (filled = visible contact, ring = hidden) and the
// selected candidate highlighted. Noisy / clean toggle. Grasps of candidates the candidate
// table's filter hides are not drawn.
#pragma once

#include "core/pipeline/ObjectSession.h"

#include <QImage>
#include <QWidget>

#include <memory>
#include <optional>
#include <vector>

namespace gf::ui {

class DepthView : public QWidget {
    Q_OBJECT
public:
    explicit DepthView(QWidget* parent = nullptr);
    void setView(std::shared_ptr<const ViewResult> view);
    void setNoisy(bool noisy);
    void setSelected(CandidateId candidate);
    /// Draw only the grasps of these candidate ids (sorted); nullopt draws all.
    void setShownCandidates(std::optional<std::vector<CandidateId>> ids);
    /// Grasps drawn by the last paint.
    int drawnGrasps() const { return drawn_; }
    const QImage& image() const { return image_; }
    std::shared_ptr<const ViewResult> view() const { return view_; }
    QSize sizeHint() const override { return {480, 300}; }

signals:
    void candidateClicked(CandidateId id);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;

private:
    void rebuild();
    QRectF imageRect() const;
    QPointF toWidget(double u, double v) const;

    bool shown(CandidateId candidate) const;

    std::shared_ptr<const ViewResult> view_;
    std::optional<std::vector<CandidateId>> shownIds_;
    int drawn_ = 0;
    bool noisy_ = true;
    CandidateId selected_ = -1;
    QImage image_;
    QRectF crop_; ///< image region shown: the returns' bounding box with a margin
    float zmin_ = 0, zmax_ = 1;
};

/// A perceptual-ish colour ramp (t in [0, 1]: dark blue -> cyan -> yellow -> red).
QColor depthColor(double t);

} // namespace gf::ui
