// One camera's depth image, colour-mapped (near = warm, far = cool) with a depth colour bar, the
// visible grasps' contacts drawn at their pixels (filled = visible contact, ring = hidden) and the
// selected candidate highlighted. Noisy / clean toggle. Grasps of candidates the candidate
// table's filter hides are not drawn; pruned candidates' grasps are drawn as grey crosses (or
// hidden, like in 3D). A left drag selects the grasps whose visible contacts fall in the
// rectangle.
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
    /// The pruned candidates (sorted ids), drawn distinctly or hidden.
    void setPruned(std::vector<CandidateId> ids);
    void setHidePruned(bool hide);
    /// Grasps drawn by the last paint, and of them pruned ones.
    int drawnGrasps() const { return drawn_; }
    int drawnPruned() const { return drawnPruned_; }
    /// Candidates with a visible contact of a drawn grasp inside `r` (widget pixels), sorted.
    std::vector<CandidateId> candidatesInRect(const QRectF& r) const;
    /// Where a grasp's contact pixel is drawn (widget pixels).
    QPointF widgetPoint(const Vec2& pixel) const { return toWidget(pixel.x(), pixel.y()); }
    const QImage& image() const { return image_; }
    std::shared_ptr<const ViewResult> view() const { return view_; }
    QSize sizeHint() const override { return {480, 300}; }

signals:
    void candidateClicked(CandidateId id);
    /// A left drag: the candidates it selects (candidatesInRect).
    void candidatesSelected(std::vector<CandidateId> ids);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;

private:
    void rebuild();
    QRectF imageRect() const;
    QPointF toWidget(double u, double v) const;
    void pick(const QPointF& at);

    bool shown(CandidateId candidate) const;
    bool isPruned(CandidateId candidate) const;
    /// Drawn at all: shown by the filter, and not a pruned one hidden.
    bool drawn(CandidateId candidate) const;

    std::shared_ptr<const ViewResult> view_;
    std::optional<std::vector<CandidateId>> shownIds_;
    int drawn_ = 0, drawnPruned_ = 0;
    std::vector<CandidateId> pruned_;
    bool hidePruned_ = false;
    std::optional<QPointF> press_; ///< where a left button went down
    QRectF band_;                  ///< the rectangle being dragged (empty: none)
    bool noisy_ = true;
    CandidateId selected_ = -1;
    QImage image_;
    QRectF crop_; ///< image region shown: the returns' bounding box with a margin
    float zmin_ = 0, zmax_ = 1;
};

/// A perceptual-ish colour ramp (t in [0, 1]: dark blue -> cyan -> yellow -> red).
QColor depthColor(double t);

} // namespace gf::ui
