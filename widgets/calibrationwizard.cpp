#include "widgets/calibrationwizard.h"

#include <QCheckBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPixmap>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace evlm::widgets {

CalibrationWizard::CalibrationWizard(const QString& boardText, QWidget* parent)
    : QDialog(parent) {
    setObjectName(QStringLiteral("calibrationWizard"));
    setWindowTitle(tr("Calibrate camera"));
    auto* layout = new QVBoxLayout(this);
    auto* intro = new QLabel(
        tr("Fix %1 to the gripper, its squares facing the camera. Let the console move the arm "
           "through the poses it proposes, or move the arm by hand (freedrive) and capture each "
           "pose: 10 or more views, the board tilted different ways and seen in different parts "
           "of the image. Then solve: the colour camera's intrinsics from the board's corners, "
           "and the camera's pose on the robot (hand-eye) from the views with the tool's pose.")
            .arg(boardText));
    intro->setWordWrap(true);
    layout->addWidget(intro);
    auto* row = new QHBoxLayout;
    m_image = new QLabel;
    m_image->setObjectName(QStringLiteral("calibrationImage"));
    m_image->setMinimumSize(480, 360);
    m_image->setAlignment(Qt::AlignCenter);
    m_image->setText(tr("No view yet"));
    row->addWidget(m_image, 2);
    auto* side = new QVBoxLayout;
    m_views = new QListWidget;
    m_views->setObjectName(QStringLiteral("calibrationViews"));
    side->addWidget(new QLabel(tr("Views")));
    side->addWidget(m_views, 1);
    m_move = new QPushButton(tr("Move through the proposed poses"));
    m_move->setObjectName(QStringLiteral("calibrationMove"));
    m_capture = new QPushButton(tr("Capture this view"));
    m_capture->setObjectName(QStringLiteral("calibrationCapture"));
    m_remove = new QPushButton(tr("Remove the selected view"));
    m_stop = new QPushButton(tr("Stop the arm"));
    m_stop->setObjectName(QStringLiteral("calibrationStop"));
    m_stop->setToolTip(tr("Stops the arm at once (not a safety function: the pendant's "
                          "emergency stop is)"));
    for (QPushButton* b : {m_move, m_capture, m_remove, m_stop})
        side->addWidget(b);
    m_distortion = new QCheckBox(tr("Estimate lens distortion"));
    m_handEye = new QCheckBox(tr("Solve the camera's pose on the robot (hand-eye)"));
    m_handEye->setChecked(true);
    side->addWidget(m_distortion);
    side->addWidget(m_handEye);
    m_solve = new QPushButton(tr("Solve"));
    m_solve->setObjectName(QStringLiteral("calibrationSolve"));
    m_save = new QPushButton(tr("Save as the rig's calibration…"));
    m_save->setObjectName(QStringLiteral("calibrationSave"));
    side->addWidget(m_solve);
    side->addWidget(m_save);
    row->addLayout(side, 1);
    layout->addLayout(row, 1);
    m_message = new QLabel;
    m_message->setObjectName(QStringLiteral("calibrationMessage"));
    m_message->setWordWrap(true);
    layout->addWidget(m_message);
    m_result = new QPlainTextEdit;
    m_result->setObjectName(QStringLiteral("calibrationResult"));
    m_result->setReadOnly(true);
    m_result->setMaximumBlockCount(400);
    layout->addWidget(m_result);

    connect(m_move, &QPushButton::clicked, this, &CalibrationWizard::moveRequested);
    connect(m_capture, &QPushButton::clicked, this, &CalibrationWizard::captureRequested);
    connect(m_stop, &QPushButton::clicked, this, &CalibrationWizard::stopRequested);
    connect(m_remove, &QPushButton::clicked, this, [this] {
        if (m_views->currentRow() >= 0)
            emit removeRequested(m_views->currentRow());
    });
    connect(m_solve, &QPushButton::clicked, this,
            [this] { emit solveRequested(m_distortion->isChecked(), m_handEye->isChecked()); });
    connect(m_save, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Save the calibration"),
                                                          QStringLiteral("calibration.json"),
                                                          tr("Calibration (*.json)"));
        if (!path.isEmpty())
            emit saveRequested(path);
    });
    update();
}

void CalibrationWizard::showView(const QImage& image, const QString& message) {
    if (!image.isNull())
        m_image->setPixmap(QPixmap::fromImage(image).scaled(m_image->size(), Qt::KeepAspectRatio,
                                                            Qt::SmoothTransformation));
    m_message->setText(message);
}

void CalibrationWizard::setViews(const QStringList& views) {
    m_views->clear();
    m_views->addItems(views);
    update();
}

void CalibrationWizard::setBusy(bool busy, const QString& what) {
    m_busy = busy;
    if (!what.isEmpty())
        m_message->setText(what);
    update();
}

void CalibrationWizard::setCanMove(bool canMove, const QString& why) {
    m_canMove = canMove;
    m_move->setToolTip(why);
    update();
}

void CalibrationWizard::setResult(const QString& text, bool canSave) {
    m_result->setPlainText(text);
    m_canSave = canSave;
    update();
}

QString CalibrationWizard::resultText() const {
    return m_result->toPlainText();
}

int CalibrationWizard::viewCount() const {
    return m_views->count();
}

void CalibrationWizard::update() {
    m_move->setEnabled(!m_busy && m_canMove);
    m_capture->setEnabled(!m_busy);
    m_remove->setEnabled(!m_busy && m_views->count() > 0);
    m_solve->setEnabled(!m_busy && m_views->count() >= 3);
    m_save->setEnabled(!m_busy && m_canSave);
    m_stop->setEnabled(m_busy);
}

} // namespace evlm::widgets
