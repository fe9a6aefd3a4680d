#pragma once

// The camera panel: the live frame with the detector's instances drawn over it (masks, boxes,
// ids and labels, each overlay toggled), zoomed with the wheel or the panel's buttons.

#include "engine/loopworker.h"

#include <QImage>
#include <QWidget>

#include <vector>

namespace evlm::widgets {

class CameraView : public QWidget {
    Q_OBJECT

public:
    explicit CameraView(QWidget* parent = nullptr);

    void setFrame(const evlm::FrameSnapshot& frame);
    /// The graph made from the frame: its ids label the detections.
    void setGraph(const evlm::SceneGraph& graph);
    /// A recorded frame with the detections' boxes and labels (their masks are not recorded).
    void setImage(const QImage& rgb, const std::vector<evlm::Detection>& boxes = {});
    void clear();

    bool hasFrame() const { return !m_rgb.isNull(); }
    const QImage& image() const { return m_rgb; }
    int detectionCount() const { return static_cast<int>(m_boxes.size()); }
    QStringList labels() const;

    void setShowMasks(bool on);
    void setShowBoxes(bool on);
    void setShowLabels(bool on);
    /// The detector's score after each label.
    void setShowScores(bool on);
    bool showMasks() const { return m_showMasks; }
    /// 1 fits the frame to the panel; 2 shows it twice as large.
    void setZoom(double zoom);
    double zoom() const { return m_zoom; }

    QSize sizeHint() const override { return {640, 480}; }

protected:
    void paintEvent(QPaintEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;

private:
    QImage m_rgb;
    QImage m_masks; ///< ARGB, the tinted masks of every detection
    std::vector<QRect> m_boxes;
    std::vector<QString> m_detected; ///< the detector's labels
    std::vector<QString> m_ids;      ///< the node id of each detection, from the graph
    std::vector<double> m_scores;    ///< the detector's score of each detection
    bool m_showMasks = true;
    bool m_showBoxes = true;
    bool m_showLabels = true;
    bool m_showScores = false;
    double m_zoom = 1.0;
};

/// The colour of detection i in every view (the VLM sees the same ones).
QColor detectionColor(std::size_t index);

} // namespace evlm::widgets
