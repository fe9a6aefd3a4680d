#include "widgets/verdictquestion.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPixmap>
#include <QPushButton>
#include <QVBoxLayout>

namespace evlm::widgets {

VerdictQuestionPanel::VerdictQuestionPanel(QWidget* parent)
    : QWidget(parent)
    , m_question(new QLabel)
    , m_why(new QLabel)
    , m_image(new QLabel)
    , m_yes(new QPushButton(tr("&Yes, it worked")))
    , m_no(new QPushButton(tr("&No, it did not")))
    , m_unsure(new QPushButton(tr("Not &sure: look again"))) {
    setObjectName(QStringLiteral("verdictQuestion"));
    auto* layout = new QVBoxLayout(this);
    auto* title = new QLabel(tr("The validator cannot tell"));
    QFont bold = title->font();
    bold.setBold(true);
    title->setFont(bold);
    m_question->setWordWrap(true);
    m_question->setObjectName(QStringLiteral("questionText"));
    m_why->setWordWrap(true);
    m_why->setStyleSheet(QStringLiteral("color: #705000"));
    m_image->setAlignment(Qt::AlignCenter);
    m_image->setObjectName(QStringLiteral("questionCrop"));
    m_yes->setObjectName(QStringLiteral("answerYes"));
    m_no->setObjectName(QStringLiteral("answerNo"));
    m_unsure->setObjectName(QStringLiteral("answerNotSure"));
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(m_yes);
    buttons->addWidget(m_no);
    buttons->addWidget(m_unsure);
    layout->addWidget(title);
    layout->addWidget(m_question);
    layout->addWidget(m_why);
    layout->addWidget(m_image);
    layout->addLayout(buttons);
    connect(m_yes, &QPushButton::clicked, this, [this] { answer(OperatorVerdict::Yes); });
    connect(m_no, &QPushButton::clicked, this, [this] { answer(OperatorVerdict::No); });
    connect(m_unsure, &QPushButton::clicked, this, [this] { answer(OperatorVerdict::Unsure); });
    clear();
}

void VerdictQuestionPanel::ask(const VerdictQuestion& q, const QImage& crop) {
    m_asking = true;
    m_crop = crop;
    m_question->setText(
        tr("Step %1: %2 The sub-goal: %3. Look at the robot and the scene, "
           "then answer.")
            .arg(q.index)
            .arg(QString::fromStdString(q.question), QString::fromStdString(q.subGoal)));
    m_why->setText(tr("Why the validator cannot tell, after %1 looks: %2")
                       .arg(q.looks)
                       .arg(QString::fromStdString(q.why)));
    m_image->setPixmap(crop.isNull() ? QPixmap() : QPixmap::fromImage(crop));
    for (QPushButton* b : {m_yes, m_no, m_unsure}) {
        b->setEnabled(true);
    }
    show();
}

void VerdictQuestionPanel::clear() {
    m_asking = false;
    m_crop = QImage();
    m_image->clear();
    for (QPushButton* b : {m_yes, m_no, m_unsure}) {
        b->setEnabled(false);
    }
    hide();
}

QString VerdictQuestionPanel::questionText() const {
    return m_question->text();
}

void VerdictQuestionPanel::answer(OperatorVerdict verdict) {
    if (!m_asking) {
        return; // an answer to nothing releases nothing
    }
    clear();
    emit answered(verdict);
}

QImage cropAround(const QImage& frame, const std::vector<ImageBox>& boxes, int maxSide) {
    if (frame.isNull()) {
        return {};
    }
    QRect r;
    for (const ImageBox& b : boxes) {
        r = r.united(QRect(b.x, b.y, b.width, b.height));
    }
    r = r.isEmpty() ? frame.rect() : r.adjusted(-24, -24, 24, 24).intersected(frame.rect());
    if (r.isEmpty()) {
        r = frame.rect();
    }
    const QImage part = frame.copy(r);
    return part.width() > maxSide || part.height() > maxSide
               ? part.scaled(maxSide, maxSide, Qt::KeepAspectRatio, Qt::SmoothTransformation)
               : part;
}

} // namespace evlm::widgets
