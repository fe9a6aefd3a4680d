#include "widgets/cameraview.h"

#include "engine/vlm/annotatedview.h"

#include <QPainter>
#include <QWheelEvent>

#include <algorithm>

namespace evlm::widgets {

QColor detectionColor(std::size_t index) {
    static const QColor palette[] = {{230, 25, 75},  {60, 180, 75},  {0, 130, 200},  {245, 130, 48},
                                     {145, 30, 180}, {70, 240, 240}, {240, 50, 230}, {210, 245, 60},
                                     {0, 128, 128},  {170, 110, 40}, {128, 0, 0},    {0, 0, 128}};
    return palette[index % std::size(palette)];
}

CameraView::CameraView(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("cameraView"));
    setMinimumSize(160, 120);
    setAttribute(Qt::WA_OpaquePaintEvent);
}

void CameraView::setFrame(const FrameSnapshot& f) {
    const cv::Mat& rgb = f.frame.rgb;
    if (rgb.empty() || rgb.type() != CV_8UC3) {
        clear();
        return;
    }
    m_rgb = QImage(rgb.data, rgb.cols, rgb.rows, static_cast<qsizetype>(rgb.step),
                   QImage::Format_RGB888)
                .copy();
    m_masks = QImage(m_rgb.size(), QImage::Format_ARGB32_Premultiplied);
    m_masks.fill(Qt::transparent);
    m_boxes.clear();
    m_detected.clear();
    m_scores.clear();
    for (std::size_t i = 0; i < f.detections.size(); ++i) {
        const auto& d = f.detections[i];
        m_boxes.emplace_back(d.box.x, d.box.y, d.box.width, d.box.height);
        m_detected.push_back(QString::fromStdString(d.label));
        m_scores.push_back(d.score);
        if (d.mask.size() != rgb.size()) {
            continue;
        }
        QColor c = detectionColor(i);
        c.setAlpha(70);
        const QRgb tint = qPremultiply(c.rgba());
        for (int y = std::max(0, d.box.y); y < std::min(rgb.rows, d.box.y + d.box.height); ++y) {
            const auto* row = d.mask.ptr<std::uint8_t>(y);
            auto* out = reinterpret_cast<QRgb*>(m_masks.scanLine(y));
            for (int x = std::max(0, d.box.x); x < std::min(rgb.cols, d.box.x + d.box.width); ++x) {
                if (row[x]) {
                    out[x] = tint;
                }
            }
        }
    }
    m_ids.assign(m_boxes.size(), QString());
    update();
}

void CameraView::setGraph(const SceneGraph& graph) {
    const auto ids = vlm::idsByDetection(graph, m_boxes.size());
    m_ids.clear();
    for (const auto& id : ids) {
        m_ids.push_back(QString::fromStdString(id));
    }
    update();
}

void CameraView::setImage(const QImage& rgb, const std::vector<Detection>& boxes) {
    m_rgb = rgb.convertToFormat(QImage::Format_RGB888);
    m_masks = {};
    m_boxes.clear();
    m_detected.clear();
    m_scores.clear();
    for (const auto& d : boxes) {
        m_boxes.emplace_back(d.box.x, d.box.y, d.box.width, d.box.height);
        m_detected.push_back(QString::fromStdString(d.label));
        m_scores.push_back(d.score);
    }
    m_ids.assign(m_boxes.size(), QString());
    update();
}

void CameraView::clear() {
    m_rgb = {};
    m_masks = {};
    m_boxes.clear();
    m_detected.clear();
    m_ids.clear();
    update();
}

QStringList CameraView::labels() const {
    QStringList out;
    for (std::size_t i = 0; i < m_boxes.size(); ++i) {
        const QString id = i < m_ids.size() ? m_ids[i] : QString();
        out << (id.isEmpty() ? m_detected[i] : id);
    }
    return out;
}

void CameraView::setShowMasks(bool on) {
    m_showMasks = on;
    update();
}

void CameraView::setShowBoxes(bool on) {
    m_showBoxes = on;
    update();
}

void CameraView::setShowLabels(bool on) {
    m_showLabels = on;
    update();
}

void CameraView::setShowScores(bool on) {
    m_showScores = on;
    update();
}

void CameraView::setZoom(double zoom) {
    m_zoom = std::clamp(zoom, 0.25, 8.0);
    update();
}

void CameraView::wheelEvent(QWheelEvent* event) {
    setZoom(m_zoom * (event->angleDelta().y() > 0 ? 1.25 : 0.8));
    event->accept();
}

void CameraView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(32, 32, 36));
    if (m_rgb.isNull()) {
        p.setPen(QColor(200, 200, 200));
        p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap,
                   tr("No camera frame yet. Press Run to start the task; the camera's view "
                      "appears here."));
        return;
    }
    const double fit = std::min(static_cast<double>(width()) / m_rgb.width(),
                                static_cast<double>(height()) / m_rgb.height());
    const double scale = fit * m_zoom;
    const QSizeF size(m_rgb.width() * scale, m_rgb.height() * scale);
    const QPointF origin((width() - size.width()) / 2, (height() - size.height()) / 2);
    p.translate(origin);
    p.scale(scale, scale);
    p.setRenderHint(QPainter::SmoothPixmapTransform, scale < 1.0);
    p.drawImage(0, 0, m_rgb);
    if (m_showMasks && !m_masks.isNull()) {
        p.drawImage(0, 0, m_masks);
    }
    p.setRenderHint(QPainter::Antialiasing);
    QFont font = p.font();
    font.setPointSizeF(std::max(5.0, 9.0 / scale));
    p.setFont(font);
    for (std::size_t i = 0; i < m_boxes.size(); ++i) {
        const QColor c = detectionColor(i);
        if (m_showBoxes) {
            p.setPen(QPen(c, 1.5 / scale));
            p.setBrush(Qt::NoBrush);
            p.drawRect(m_boxes[i]);
        }
        if (m_showLabels) {
            const QString id = i < m_ids.size() ? m_ids[i] : QString();
            QString text = id.isEmpty() || id == m_detected[i]
                               ? m_detected[i]
                               : id + QStringLiteral(" (") + m_detected[i] + QLatin1Char(')');
            if (m_showScores && i < m_scores.size()) {
                text += QStringLiteral(" %1").arg(m_scores[i], 0, 'f', 2);
            }
            const QRectF bounds = p.fontMetrics().boundingRect(text);
            const QPointF at(m_boxes[i].left(), std::max(bounds.height(), 1.0 * m_boxes[i].top()));
            p.fillRect(QRectF(at.x(), at.y() - bounds.height(), bounds.width() + 4 / scale,
                              bounds.height()),
                       c);
            p.setPen(Qt::white);
            p.drawText(QPointF(at.x() + 2 / scale, at.y() - p.fontMetrics().descent()), text);
        }
    }
}

} // namespace evlm::widgets
