#pragma once

// Step approval: the proposed step with its stage, sub-goal and the plan verifier's findings,
// and the operator's answers (Approve, Edit, Skip, Insert, Stop), each with a shortcut. The
// buttons work only while a proposal waits; the answer names the proposal it is about, so an
// answer can never release a different step.

#include "engine/taskloop.h"

#include <QDialog>
#include <QWidget>

#include <optional>

class QComboBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPushButton;
class QSlider;
class QTimer;

namespace evlm::widgets {

/// A form for one step that offers only what can be valid: the four primitives, the objects of
/// the graph, in and on for a PLACE; OK is enabled only for a step without problems.
class StepEditor : public QDialog {
    Q_OBJECT

public:
    StepEditor(const evlm::SceneGraph& graph, const evlm::Action& initial, const QString& title,
               QWidget* parent = nullptr);

    evlm::Action action() const;
    QString note() const;
    /// Why the step as entered cannot run; empty when it can.
    QString problem() const;

    QComboBox* primitiveBox() const { return m_primitive; }
    QComboBox* objectBox() const { return m_object; }
    QComboBox* relationBox() const { return m_relation; }
    QComboBox* targetBox() const { return m_target; }
    QLineEdit* noteEdit() const { return m_note; }

private:
    void refresh();

    QComboBox* m_primitive;
    QComboBox* m_object;
    QComboBox* m_relation;
    QComboBox* m_target;
    QLineEdit* m_note;
    QLabel* m_problem;
    QPushButton* m_ok;
};

class ApprovalPanel : public QWidget {
    Q_OBJECT

public:
    explicit ApprovalPanel(QWidget* parent = nullptr);

    /// A proposal waits for the operator: shown, and the buttons enabled.
    void showProposal(const evlm::StepProposal& proposal, const evlm::SceneGraph& graph);
    /// Nothing waits (decided, stopped, or the run ended).
    void clearProposal();
    std::optional<evlm::StepProposal> proposal() const { return m_proposal; }

    /// The actions, for the main window's menu and shortcuts.
    QAction* approveAction() const { return m_approve; }
    QAction* editAction() const { return m_edit; }
    QAction* skipAction() const { return m_skip; }
    QAction* insertAction() const { return m_insert; }

    /// Tests and scripted operators: the editor's answer without the dialog.
    void decideEdit(const evlm::Action& action, const QString& note);
    void decideInsert(const evlm::Action& action, const QString& note);

    /// The twin preview's scrubber: the sample shown, and the replay (tests drive them).
    QSlider* previewScrubber() const { return m_scrub; }
    bool isReplaying() const;
    void replayPreview();

signals:
    /// `serial` names the proposal the decision answers (StepProposal::serial).
    void decided(int serial, const evlm::Decision& decision);
    void stopRequested();
    /// The twin's preview at one sample of its path, for the 3D view to draw as a ghost arm;
    /// `collides` when the twin found a collision on the way.
    void previewPose(const evlm::TwinPose& pose, bool collides);
    /// No preview to show (nothing waits, or the twin has no path for it).
    void previewCleared();

private:
    void decide(evlm::Decision::Kind kind, const evlm::Action& action = {},
                const QString& note = {});
    void openEditor(evlm::Decision::Kind kind);

    std::optional<evlm::StepProposal> m_proposal;
    evlm::SceneGraph m_graph;
    QLabel* m_title;
    QLabel* m_step;
    QLabel* m_subGoal;
    QListWidget* m_findings;
    QLabel* m_twinSummary;
    QListWidget* m_twin;
    QSlider* m_scrub;
    QPushButton* m_replay;
    QTimer* m_replayTimer;
    QAction* m_approve;
    QAction* m_edit;
    QAction* m_skip;
    QAction* m_insert;
};

} // namespace evlm::widgets
