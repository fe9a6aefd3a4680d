#pragma once

// The operator's verdict: when the validator cannot tell whether a step worked (the object
// hidden, missed by the detector, the arm in the way) and the loop has looked again, the
// console asks. The question in words, the validator's reason, the camera's crop of the objects
// involved, and Yes / No / Not sure. The answer is the operator's verdict: it reaches the planner
// like any feedback, and the session records it. Nothing is guessed while it waits.

#include "engine/taskloop.h"

#include <QImage>
#include <QWidget>

#include <optional>

class QLabel;
class QPushButton;

namespace evlm::widgets {

class VerdictQuestionPanel : public QWidget {
    Q_OBJECT

public:
    explicit VerdictQuestionPanel(QWidget* parent = nullptr);

    /// Shows the question with `crop` (the objects in the last frame; may be null); the buttons
    /// work until an answer is given or clear() is called.
    void ask(const evlm::VerdictQuestion& question, const QImage& crop);
    /// No question waits (answered, stopped, the run ended).
    void clear();
    bool isAsking() const { return m_asking; }

    QString questionText() const;
    const QImage& crop() const { return m_crop; }
    /// As the buttons do (tests, shortcuts).
    void answer(evlm::OperatorVerdict verdict);

signals:
    void answered(evlm::OperatorVerdict verdict);

private:
    QLabel* m_question;
    QLabel* m_why;
    QLabel* m_image;
    QPushButton* m_yes;
    QPushButton* m_no;
    QPushButton* m_unsure;
    QImage m_crop;
    bool m_asking = false;
};

/// The part of `frame` that shows the boxes (image pixels), with a margin, scaled to at most
/// `maxSide` pixels; the whole frame scaled when no box is given.
QImage cropAround(const QImage& frame, const std::vector<evlm::ImageBox>& boxes, int maxSide = 320);

} // namespace evlm::widgets
