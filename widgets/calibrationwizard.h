#pragma once

// Tools › Calibrate camera: the operator's side of a calibration session. The board on the
// gripper in view of the camera; each view captured (the console moves the arm through the
// poses it proposes, or the operator moves it by hand and captures), the board's corners shown
// on the image; then intrinsics and hand-eye solved, with the reprojection error of every view
// and the residual of every pose, outliers named; then saved as the rig's calibration file.
// A view of the session only: app/ does the capturing and the solving.

#include <QDialog>
#include <QImage>
#include <QStringList>

class QCheckBox;
class QLabel;
class QListWidget;
class QPlainTextEdit;
class QPushButton;

namespace evlm::widgets {

class CalibrationWizard : public QDialog {
    Q_OBJECT

public:
    explicit CalibrationWizard(const QString& boardText, QWidget* parent = nullptr);

    /// The last view: the image with the board's corners drawn, and what came of it.
    void showView(const QImage& image, const QString& message);
    void setViews(const QStringList& views);
    void setBusy(bool busy, const QString& what = {});
    void setCanMove(bool canMove, const QString& why = {});
    void setResult(const QString& text, bool canSave);
    QString resultText() const;
    int viewCount() const;

signals:
    void moveRequested();
    void captureRequested();
    void removeRequested(int index);
    void solveRequested(bool distortion, bool handEye);
    void saveRequested(const QString& path);
    void stopRequested();

private:
    QLabel* m_image;
    QLabel* m_message;
    QListWidget* m_views;
    QPlainTextEdit* m_result;
    QPushButton* m_move;
    QPushButton* m_capture;
    QPushButton* m_remove;
    QPushButton* m_solve;
    QPushButton* m_save;
    QPushButton* m_stop;
    QCheckBox* m_distortion;
    QCheckBox* m_handEye;
    bool m_canMove = false;
    bool m_busy = false;
    bool m_canSave = false;
    void update();
};

} // namespace evlm::widgets
