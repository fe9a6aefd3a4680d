#pragma once

// The plan panel: the explore and complete stages with their sub-goals and steps, the step at
// hand highlighted, placeholders marked, the plan verifier's findings beside the steps they are
// about, and the planner's chain of thought folded away until asked for.

#include "engine/loopworker.h"

#include <QWidget>

class QGroupBox;
class QLabel;
class QPlainTextEdit;
class QTextBrowser;
class QTreeWidget;

namespace evlm::widgets {

class PlanView : public QWidget {
    Q_OBJECT

public:
    explicit PlanView(QWidget* parent = nullptr);

    void setPlan(const evlm::PlanSnapshot& plan);
    /// Highlights the step waiting to run (the first of the active stage).
    void setCurrent(const evlm::StepProposal& proposal);
    void clear();

    QTreeWidget* tree() const { return m_tree; }
    /// The text of the highlighted row, empty when none is.
    QString currentStepText() const;
    bool reasoningVisible() const;

private:
    QTreeWidget* m_tree;
    QGroupBox* m_reasoningBox;
    QTextBrowser* m_reasoning;
    QPlainTextEdit* m_status;
};

} // namespace evlm::widgets
