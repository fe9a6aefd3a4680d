#include "widgets/planview.h"

#include <QGroupBox>
#include <QHeaderView>
#include <QLabel>
#include <QPlainTextEdit>
#include <QTextBrowser>
#include <QTreeWidget>
#include <QVBoxLayout>

namespace evlm::widgets {

namespace {

constexpr int kStepRole = Qt::UserRole + 1;

QString stepText(const Action& a) {
    return QString::fromStdString(toText(a));
}

bool hasPlaceholder(const Action& a) {
    return a.object.isPlaceholder() || a.target.isPlaceholder();
}

} // namespace

PlanView::PlanView(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("planView"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    // Read-only text of two lines, not a label: its text changes at every plan, and a label
    // would make the whole main window lay itself out again each time (tens of ms).
    m_status = new QPlainTextEdit(tr("No plan yet."));
    m_status->setObjectName(QStringLiteral("planStatus"));
    m_status->setReadOnly(true);
    m_status->setFrameShape(QFrame::NoFrame);
    m_status->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_status->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_status->setFixedHeight(2 * m_status->fontMetrics().lineSpacing() + 8);
    m_status->viewport()->setAutoFillBackground(false);
    layout->addWidget(m_status);
    m_tree = new QTreeWidget;
    m_tree->setObjectName(QStringLiteral("planTree"));
    m_tree->setColumnCount(2);
    m_tree->setHeaderLabels({tr("Stage / step"), tr("Verifier")});
    m_tree->header()->setStretchLastSection(false);
    m_tree->header()->setSectionResizeMode(0, QHeaderView::Stretch);
    m_tree->header()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
    m_tree->setWordWrap(true);
    // Scroll bars that come and go re-lay the whole window: keep them put.
    m_tree->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOn);
    m_tree->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_tree->setRootIsDecorated(true);
    m_tree->setAlternatingRowColors(true);
    layout->addWidget(m_tree, 1);
    m_reasoningBox = new QGroupBox(tr("Planner's reasoning"));
    m_reasoningBox->setCheckable(true);
    m_reasoningBox->setChecked(false);
    auto* inner = new QVBoxLayout(m_reasoningBox);
    m_reasoning = new QTextBrowser;
    m_reasoning->setObjectName(QStringLiteral("planReasoning"));
    m_reasoning->setVisible(false);
    inner->addWidget(m_reasoning);
    connect(m_reasoningBox, &QGroupBox::toggled, m_reasoning, &QWidget::setVisible);
    layout->addWidget(m_reasoningBox);
}

void PlanView::clear() {
    m_tree->clear();
    m_reasoning->clear();
    m_status->setPlainText(tr("No plan yet."));
}

void PlanView::setPlan(const PlanSnapshot& snapshot) {
    const PlannerOutput& out = snapshot.output;
    m_tree->clear();
    m_reasoning->setPlainText(QString::fromStdString(out.plan.reasoning));
    if (out.impossible) {
        m_status->setPlainText(tr("The planner judges the goal impossible: %1")
                                   .arg(QString::fromStdString(out.impossibleReason)));
        return;
    }
    if (out.plan.isDone()) {
        m_status->setPlainText(tr("The planner judges the goal reached: no stage left."));
        return;
    }
    m_status->setPlainText(out.plan.explore ? tr("Information is missing: the explore stage runs "
                                                 "first.")
                                            : tr("Nothing to explore: the complete stage runs."));
    const auto active = out.plan.activeStage();
    for (StageKind kind : {StageKind::Explore, StageKind::Complete}) {
        const StagePlan* stage = out.plan.stage(kind);
        if (!stage) {
            continue;
        }
        auto* top = new QTreeWidgetItem(m_tree);
        top->setText(0, (kind == StageKind::Explore ? tr("Explore — sub-goal: %1")
                                                    : tr("Complete — sub-goal: %1"))
                            .arg(QString::fromStdString(stage->subGoal)));
        QFont bold = top->font(0);
        bold.setBold(true);
        top->setFont(0, bold);
        top->setToolTip(0, top->text(0));
        for (std::size_t i = 0; i < stage->steps.size(); ++i) {
            const Action& a = stage->steps[i];
            auto* item = new QTreeWidgetItem(top);
            item->setText(0, QStringLiteral("%1. %2").arg(i + 1).arg(stepText(a)));
            item->setData(0, kStepRole, stepText(a));
            item->setToolTip(0, stepText(a));
            if (hasPlaceholder(a)) {
                QFont italic = item->font(0);
                italic.setItalic(true);
                item->setFont(0, italic);
                item->setForeground(0, QColor(150, 90, 0));
                item->setToolTip(0, tr("A placeholder: exploration decides this object."));
            }
            QStringList findings;
            for (const auto& f : snapshot.findings) {
                if (f.stage == kind && f.step == static_cast<int>(i)) {
                    findings << QString::fromStdString(f.message);
                }
            }
            if (!findings.isEmpty()) {
                item->setText(1, findings.join(QStringLiteral("; ")));
                item->setForeground(1, QColor(190, 40, 40));
                item->setToolTip(1, findings.join(QLatin1Char('\n')));
            }
            if (active && *active == kind && i == 0) {
                for (int c = 0; c < 2; ++c) {
                    item->setBackground(c, QColor(255, 236, 160));
                }
                QFont f = item->font(0);
                f.setBold(true);
                item->setFont(0, f);
                m_tree->setCurrentItem(item);
            }
        }
    }
    m_tree->expandAll();
}

void PlanView::setCurrent(const StepProposal& proposal) {
    for (int t = 0; t < m_tree->topLevelItemCount(); ++t) {
        QTreeWidgetItem* top = m_tree->topLevelItem(t);
        for (int c = 0; c < top->childCount(); ++c) {
            QTreeWidgetItem* item = top->child(c);
            if (item->data(0, kStepRole).toString() == stepText(proposal.step) &&
                item->background(0).color() == QColor(255, 236, 160)) {
                m_tree->setCurrentItem(item);
                return;
            }
        }
    }
}

QString PlanView::currentStepText() const {
    const QTreeWidgetItem* item = m_tree->currentItem();
    return item ? item->data(0, kStepRole).toString() : QString();
}

bool PlanView::reasoningVisible() const {
    return m_reasoningBox->isChecked();
}

} // namespace evlm::widgets
