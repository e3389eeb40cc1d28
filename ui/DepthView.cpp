#include "ui/DepthView.h"

#include <QMouseEvent>
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <vector>

namespace gf::ui {

QColor depthColor(double t) {
    // Piecewise-linear ramp through a few control colours.
    static const double stops[][3] = {{0.19, 0.07, 0.23}, {0.16, 0.47, 0.96}, {0.10, 0.90, 0.70},
                                      {0.75, 0.95, 0.20}, {0.98, 0.55, 0.10}, {0.70, 0.05, 0.02}};
    t = std::clamp(t, 0.0, 1.0) * 5.0;
    const int i = std::min(4, int(t));
    const double f = t - i;
    auto mix = [&](int c) { return stops[i][c] * (1 - f) + stops[i + 1][c] * f; };
    return QColor::fromRgbF(float(mix(0)), float(mix(1)), float(mix(2)));
}

DepthView::DepthView(QWidget* parent) : QWidget(parent) {
    setObjectName("depthView");
    setMinimumSize(240, 160);
}

void DepthView::setView(std::shared_ptr<const ViewResult> view) {
    view_ = std::move(view);
    rebuild();
}

void DepthView::setNoisy(bool noisy) {
    noisy_ = noisy;
    rebuild();
}

void DepthView::setSelected(CandidateId candidate) {
    selected_ = candidate;
    update();
}

void DepthView::setShownCandidates(std::optional<std::vector<CandidateId>> ids) {
    if (ids)
        std::sort(ids->begin(), ids->end());
    if (ids == shownIds_)
        return;
    shownIds_ = std::move(ids);
    update();
}

bool DepthView::shown(CandidateId candidate) const {
    return !shownIds_ || std::binary_search(shownIds_->begin(), shownIds_->end(), candidate);
}

void DepthView::rebuild() {
    image_ = QImage();
    if (view_) {
        // The ramp sampled once (QColor per pixel cost ~15 ms on a 640 x 480 image).
        static const std::vector<QRgb> ramp = [] {
            std::vector<QRgb> r(1024);
            for (std::size_t i = 0; i < r.size(); ++i)
                r[i] = depthColor(double(i) / double(r.size() - 1)).rgb();
            return r;
        }();
        const DepthImage& d = noisy_ ? view_->noisy : view_->clean;
        zmin_ = 1e9f;
        zmax_ = 0;
        for (float z : d.depth)
            if (z > 0) {
                zmin_ = std::min(zmin_, z);
                zmax_ = std::max(zmax_, z);
            }
        if (zmax_ <= zmin_) {
            zmin_ = 0;
            zmax_ = std::max(zmax_, 1.0f);
        }
        image_ = QImage(d.width, d.height, QImage::Format_RGB32);
        int u0 = d.width, v0 = d.height, u1 = -1, v1 = -1;
        for (int v = 0; v < d.height; ++v) {
            auto* row = reinterpret_cast<QRgb*>(image_.scanLine(v));
            for (int u = 0; u < d.width; ++u) {
                const float z = d.at(u, v);
                if (z > 0) {
                    u0 = std::min(u0, u);
                    u1 = std::max(u1, u);
                    v0 = std::min(v0, v);
                    v1 = std::max(v1, v);
                }
                // Near is warm: invert so the closest surface is red.
                const double t = 1.0 - (z - zmin_) / (zmax_ - zmin_);
                row[u] = z > 0 ? ramp[std::size_t(std::clamp(t, 0.0, 1.0) * 1023.0 + 0.5)]
                               : qRgb(24, 24, 28);
            }
        }
        // Show the object, not the empty image around it: its bounding box plus 25 %.
        crop_ = QRectF(0, 0, d.width, d.height);
        if (u1 >= u0) {
            const double w = (u1 - u0 + 1) * 1.5 + 8, h = (v1 - v0 + 1) * 1.5 + 8;
            const QPointF c((u0 + u1 + 1) / 2.0, (v0 + v1 + 1) / 2.0);
            crop_ = QRectF(c.x() - w / 2, c.y() - h / 2, w, h).intersected(crop_);
        }
    }
    update();
}

QRectF DepthView::imageRect() const {
    if (image_.isNull())
        return {};
    const QRectF area = rect().adjusted(4, 4, -70, -4);
    const double s = std::min(area.width() / crop_.width(), area.height() / crop_.height());
    const QSizeF sz(crop_.width() * s, crop_.height() * s);
    return QRectF(area.topLeft() +
                      QPointF((area.width() - sz.width()) / 2, (area.height() - sz.height()) / 2),
                  sz);
}

QPointF DepthView::toWidget(double u, double v) const {
    const QRectF r = imageRect();
    const double s = r.width() / crop_.width();
    return r.topLeft() + QPointF((u - crop_.x()) * s, (v - crop_.y()) * s);
}

void DepthView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    drawn_ = 0;
    drawnPruned_ = 0;
    p.fillRect(rect(), QColor(40, 42, 48));
    if (!view_) {
        p.setPen(Qt::lightGray);
        p.drawText(rect(), Qt::AlignCenter, tr("Choose a camera to see its depth image"));
        return;
    }
    const QRectF r = imageRect();
    p.drawImage(r, image_, crop_);
    p.setRenderHint(QPainter::Antialiasing);
    // Grasps visible in this view, at their contact pixels.
    for (const ViewGrasp& g : view_->grasps) {
        if (!drawn(g.candidate))
            continue;
        ++drawn_;
        const bool sel = g.candidate == selected_;
        QPointF pts[2];
        const std::size_t n = std::min<std::size_t>(2, g.pixels.size());
        for (std::size_t k = 0; k < n; ++k)
            pts[k] = toWidget(g.pixels[k].x(), g.pixels[k].y());
        if (n == 2 && sel) {
            p.setPen(QPen(QColor(255, 240, 40), 3));
            p.drawLine(pts[0], pts[1]);
        }
        if (isPruned(g.candidate) && !sel) {
            // Pruned: a grey cross per contact, unlike the white dots of kept grasps.
            ++drawnPruned_;
            p.setPen(QPen(QColor(150, 150, 150), 1.5));
            for (std::size_t k = 0; k < n; ++k) {
                p.drawLine(pts[k] + QPointF(-3, -3), pts[k] + QPointF(3, 3));
                p.drawLine(pts[k] + QPointF(-3, 3), pts[k] + QPointF(3, -3));
            }
            continue;
        }
        for (std::size_t k = 0; k < n; ++k) {
            const bool vis = k < g.visibility.size() && g.visibility[k].visible();
            const double rad = sel ? 6 : 2;
            p.setPen(sel ? QPen(QColor(255, 240, 40), 2)
                         : QPen(vis ? QColor(255, 255, 255) : QColor(255, 255, 255, 110), 1));
            p.setBrush(vis ? QBrush(sel ? QColor(255, 240, 40) : QColor(255, 255, 255))
                           : Qt::NoBrush);
            p.drawEllipse(pts[k], rad, rad);
        }
    }
    // Depth colour bar.
    const QRectF bar(width() - 60, 14, 14, height() - 28);
    for (int y = 0; y < int(bar.height()); ++y) {
        const double t = 1.0 - y / bar.height(); // top = near (warm)
        p.setPen(depthColor(t));
        p.drawLine(QPointF(bar.left(), bar.top() + y), QPointF(bar.right(), bar.top() + y));
    }
    p.setPen(Qt::white);
    p.setBrush(Qt::NoBrush);
    p.drawRect(bar);
    p.drawText(QPointF(bar.right() + 3, bar.top() + 8), QString::number(zmin_, 'f', 3));
    p.drawText(QPointF(bar.right() + 3, bar.bottom()), QString::number(zmax_, 'f', 3));
    p.drawText(QPointF(bar.left() - 2, bar.top() - 3), QStringLiteral("depth m"));
    if (!band_.isNull()) {
        p.setPen(QPen(QColor(120, 200, 255), 1, Qt::DashLine));
        p.setBrush(QColor(120, 200, 255, 40));
        p.drawRect(band_);
    }
    const QString grasps =
        shownIds_ ? tr("%1 of %2 visible grasps (filtered)").arg(drawn_).arg(view_->grasps.size())
                  : tr("%1 visible grasps").arg(view_->grasps.size());
    p.drawText(QPointF(r.left() + 6, r.top() + 16), tr("view %1 · %2 · %3")
                                                        .arg(view_->pose.index)
                                                        .arg(noisy_ ? tr("noisy") : tr("clean"))
                                                        .arg(grasps));
}

void DepthView::setPruned(std::vector<CandidateId> ids) {
    std::sort(ids.begin(), ids.end());
    if (ids == pruned_)
        return;
    pruned_ = std::move(ids);
    update();
}

void DepthView::setHidePruned(bool hide) {
    if (hide == hidePruned_)
        return;
    hidePruned_ = hide;
    update();
}

bool DepthView::isPruned(CandidateId candidate) const {
    return std::binary_search(pruned_.begin(), pruned_.end(), candidate);
}

bool DepthView::drawn(CandidateId candidate) const {
    return shown(candidate) && !(hidePruned_ && isPruned(candidate));
}

std::vector<CandidateId> DepthView::candidatesInRect(const QRectF& r) const {
    std::vector<CandidateId> out;
    if (!view_ || image_.isNull())
        return out;
    for (const ViewGrasp& g : view_->grasps) {
        if (!drawn(g.candidate))
            continue;
        for (std::size_t k = 0; k < g.pixels.size(); ++k)
            if (k < g.visibility.size() && g.visibility[k].visible() &&
                r.contains(toWidget(g.pixels[k].x(), g.pixels[k].y()))) {
                out.push_back(g.candidate);
                break;
            }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

void DepthView::mouseMoveEvent(QMouseEvent* e) {
    if (!press_ || !(e->buttons() & Qt::LeftButton))
        return;
    const QPointF d = e->position() - *press_;
    if (band_.isNull() && std::abs(d.x()) + std::abs(d.y()) < 5)
        return; // a click, not yet a drag
    band_ = QRectF(*press_, e->position()).normalized();
    update();
}

void DepthView::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() != Qt::LeftButton || !press_)
        return;
    press_.reset();
    if (band_.isNull()) {
        pick(e->position());
        return;
    }
    const QRectF r = band_;
    band_ = QRectF();
    update();
    emit candidatesSelected(candidatesInRect(r));
}

void DepthView::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton) {
        press_ = e->position();
        band_ = QRectF();
    }
}

void DepthView::pick(const QPointF& at) {
    if (!view_ || image_.isNull())
        return;
    CandidateId best = -1;
    double bestD = 10.0; // pixels on screen
    for (const ViewGrasp& g : view_->grasps)
        for (const Vec2& px : g.pixels) {
            if (!drawn(g.candidate))
                break;
            const QPointF q = toWidget(px.x(), px.y());
            const double d = std::hypot(q.x() - at.x(), q.y() - at.y());
            if (d < bestD) {
                bestD = d;
                best = g.candidate;
            }
        }
    if (best >= 0)
        emit candidateClicked(best);
}

} // namespace gf::ui
