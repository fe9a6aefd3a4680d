#include "widgets/approvalpanel.h"

#include <QAction>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace evlm::widgets {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

} // namespace

StepEditor::StepEditor(const SceneGraph& graph, const Action& initial, const QString& title,
                       QWidget* parent)
    : QDialog(parent) {
    setObjectName(QStringLiteral("stepEditor"));
    setWindowTitle(title);
    auto* form = new QFormLayout(this);
    m_primitive = new QComboBox;
    for (Primitive p : {Primitive::Grasp, Primitive::Place, Primitive::Open, Primitive::Close}) {
        m_primitive->addItem(q(std::string(nameOf(p))), static_cast<int>(p));
    }
    m_object = new QComboBox;
    m_target = new QComboBox;
    for (const auto& n : graph.nodes) {
        const QString label = q(n.id) + QStringLiteral(" (") + q(n.category) + QLatin1Char(')');
        m_object->addItem(label, q(n.id));
        m_target->addItem(label, q(n.id));
    }
    m_relation = new QComboBox;
    m_relation->addItem(tr("in"), QStringLiteral("in"));
    m_relation->addItem(tr("on"), QStringLiteral("on"));
    m_note = new QLineEdit;
    m_note->setPlaceholderText(tr("Why (the planner reads it at its next call)"));
    m_problem = new QLabel;
    m_problem->setWordWrap(true);
    m_problem->setStyleSheet(QStringLiteral("color: #b02020"));
    form->addRow(tr("Primitive"), m_primitive);
    form->addRow(tr("Object"), m_object);
    form->addRow(tr("Relation"), m_relation);
    form->addRow(tr("Target"), m_target);
    form->addRow(tr("Note"), m_note);
    form->addRow(m_problem);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    m_ok = buttons->button(QDialogButtonBox::Ok);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);

    m_primitive->setCurrentIndex(m_primitive->findData(static_cast<int>(initial.primitive)));
    if (int i = m_object->findData(q(initial.object.id)); i >= 0) {
        m_object->setCurrentIndex(i);
    }
    if (int i = m_target->findData(q(initial.target.id)); i >= 0) {
        m_target->setCurrentIndex(i);
    }
    if (initial.relation) {
        m_relation->setCurrentIndex(*initial.relation == PlaceRelation::In ? 0 : 1);
    }
    for (QComboBox* box : {m_primitive, m_object, m_relation, m_target}) {
        connect(box, &QComboBox::currentIndexChanged, this, &StepEditor::refresh);
    }
    refresh();
}

Action StepEditor::action() const {
    const auto p = static_cast<Primitive>(m_primitive->currentData().toInt());
    const ObjectRef object = ObjectRef::node(m_object->currentData().toString().toStdString());
    if (p == Primitive::Place) {
        return Action::place(object,
                             m_relation->currentData().toString() == QLatin1String("in")
                                 ? PlaceRelation::In
                                 : PlaceRelation::On,
                             ObjectRef::node(m_target->currentData().toString().toStdString()));
    }
    return p == Primitive::Grasp  ? Action::grasp(object)
           : p == Primitive::Open ? Action::open(object)
                                  : Action::close(object);
}

QString StepEditor::note() const {
    return m_note->text().trimmed();
}

QString StepEditor::problem() const {
    if (m_object->count() == 0) {
        return tr("The scene graph has no objects to act on.");
    }
    const auto problems = action().problems();
    return problems.empty() ? QString() : q(problems.front());
}

void StepEditor::refresh() {
    const bool place =
        static_cast<Primitive>(m_primitive->currentData().toInt()) == Primitive::Place;
    m_relation->setEnabled(place);
    m_target->setEnabled(place);
    const QString p = problem();
    m_problem->setText(p);
    m_ok->setEnabled(p.isEmpty());
}

ApprovalPanel::ApprovalPanel(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("approvalPanel"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(6, 6, 6, 6);
    m_title = new QLabel;
    m_title->setObjectName(QStringLiteral("approvalTitle"));
    m_title->setWordWrap(true);
    QFont f = m_title->font();
    f.setBold(true);
    m_title->setFont(f);
    m_step = new QLabel;
    m_step->setObjectName(QStringLiteral("approvalStep"));
    QFont big = m_step->font();
    big.setPointSizeF(big.pointSizeF() * 1.3);
    big.setBold(true);
    m_step->setFont(big);
    m_step->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_subGoal = new QLabel;
    m_subGoal->setWordWrap(true);
    m_findings = new QListWidget;
    m_findings->setObjectName(QStringLiteral("approvalFindings"));
    m_findings->setFixedHeight(90);
    m_findings->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOn); // see PlanView
    layout->addWidget(m_title);
    layout->addWidget(m_step);
    layout->addWidget(m_subGoal);
    layout->addWidget(m_findings);

    // The digital twin's preview: what it foresees, and its motion to replay and scrub in the
    // 3D view. It never moves the robot.
    m_twinSummary = new QLabel;
    m_twinSummary->setObjectName(QStringLiteral("twinSummary"));
    m_twinSummary->setWordWrap(true);
    m_twin = new QListWidget;
    m_twin->setObjectName(QStringLiteral("twinProblems"));
    m_twin->setFixedHeight(60);
    m_scrub = new QSlider(Qt::Horizontal);
    m_scrub->setObjectName(QStringLiteral("twinScrubber"));
    m_scrub->setToolTip(tr("Scrub through the twin's preview of the step in the 3D view"));
    m_replay = new QPushButton(tr("Replay preview"));
    m_replay->setObjectName(QStringLiteral("twinReplay"));
    m_replay->setToolTip(tr("Play the step on the twin again in the 3D view (the robot does not "
                            "move)"));
    m_replayTimer = new QTimer(this);
    m_replayTimer->setInterval(40);
    auto* twinRow = new QHBoxLayout;
    twinRow->addWidget(m_scrub, 1);
    twinRow->addWidget(m_replay);
    layout->addWidget(m_twinSummary);
    layout->addWidget(m_twin);
    layout->addLayout(twinRow);
    connect(m_scrub, &QSlider::valueChanged, this, [this](int i) {
        if (!m_proposal || !m_proposal->twin || i < 0 ||
            i >= static_cast<int>(m_proposal->twin->path.size())) {
            return;
        }
        emit previewPose(m_proposal->twin->path[static_cast<std::size_t>(i)],
                         !m_proposal->twin->collisions.empty());
    });
    connect(m_replay, &QPushButton::clicked, this, &ApprovalPanel::replayPreview);
    connect(m_replayTimer, &QTimer::timeout, this, [this] {
        // Two samples a tick: the twin samples at 50 Hz, the tick is 40 ms, so about real time.
        const int next = m_scrub->value() + 2;
        if (next > m_scrub->maximum()) {
            // The replay rests where the gripper acts (closes on the object, lets it go), the
            // pose worth a look: the path itself ends back at home.
            m_replayTimer->stop();
            m_scrub->setValue(m_scrub->maximum());
            const auto& path = m_proposal->twin->path;
            int key = static_cast<int>(path.size()) / 2;
            for (std::size_t i = 1; i < path.size(); ++i) {
                if (std::abs(path[i].gripper - path.front().gripper) > 0.5) {
                    key = static_cast<int>(i);
                    break;
                }
            }
            m_scrub->setValue(key);
            return;
        }
        m_scrub->setValue(next);
    });

    auto makeAction = [this](const QString& text, const QKeySequence& key, const char* name) {
        auto* a = new QAction(text, this);
        a->setShortcut(key);
        a->setShortcutContext(Qt::WindowShortcut);
        a->setObjectName(QLatin1String(name));
        a->setToolTip(QStringLiteral("%1 (%2)").arg(text, key.toString(QKeySequence::NativeText)));
        return a;
    };
    m_approve = makeAction(tr("Approve"), QKeySequence(Qt::CTRL | Qt::Key_Return), "actionApprove");
    m_edit = makeAction(tr("Edit…"), QKeySequence(Qt::CTRL | Qt::Key_E), "actionEdit");
    m_skip = makeAction(tr("Skip"), QKeySequence(Qt::CTRL | Qt::Key_K), "actionSkip");
    m_insert = makeAction(tr("Insert…"), QKeySequence(Qt::CTRL | Qt::Key_I), "actionInsert");
    auto* grid = new QGridLayout;
    int column = 0;
    for (QAction* a : {m_approve, m_edit, m_skip, m_insert}) {
        auto* b = new QToolButton;
        b->setDefaultAction(a);
        b->setToolButtonStyle(Qt::ToolButtonTextOnly);
        b->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
        grid->addWidget(b, 0, column++);
    }
    auto* stop = new QPushButton(tr("Stop (Esc)"));
    stop->setObjectName(QStringLiteral("approvalStop"));
    grid->addWidget(stop, 1, 0, 1, column);
    layout->addLayout(grid);
    layout->addStretch(1);
    connect(m_approve, &QAction::triggered, this, [this] { decide(Decision::Kind::Approve); });
    connect(m_skip, &QAction::triggered, this, [this] { decide(Decision::Kind::Skip); });
    connect(m_edit, &QAction::triggered, this, [this] { openEditor(Decision::Kind::Edit); });
    connect(m_insert, &QAction::triggered, this, [this] { openEditor(Decision::Kind::Insert); });
    connect(stop, &QPushButton::clicked, this, &ApprovalPanel::stopRequested);
    clearProposal();
}

void ApprovalPanel::showProposal(const StepProposal& p, const SceneGraph& graph) {
    m_proposal = p;
    m_graph = graph;
    m_title->setText(tr("Step %1 waits for your approval (%2 stage)")
                         .arg(p.index)
                         .arg(q(std::string(nameOf(p.stage)))));
    m_step->setText(q(toText(p.step)));
    m_subGoal->setText(tr("Sub-goal: %1").arg(q(p.subGoal)));
    m_findings->clear();
    if (p.findings.empty()) {
        m_findings->addItem(tr("The plan verifier found nothing wrong."));
    }
    for (const auto& f : p.findings) {
        m_findings->addItem(q(f.message));
    }
    m_twin->clear();
    m_replayTimer->stop();
    if (!p.twin) {
        m_twinSummary->setText(tr("No twin preview for this step."));
        m_twinSummary->setStyleSheet(QString());
    } else if (p.twin->clear()) {
        m_twinSummary->setText(
            tr("Twin preview: reachable, no collision; %1")
                .arg(p.twin->holdsAfter.empty()
                         ? tr("the gripper ends empty.")
                         : tr("the gripper ends holding %1.").arg(q(p.twin->holdsAfter))));
        m_twinSummary->setStyleSheet(QStringLiteral("color: #1b5e20;"));
    } else {
        m_twinSummary->setText(!p.twin->ran ? tr("Twin preview: it could not play this step.")
                               : !p.twin->reachable
                                   ? tr("Twin preview: UNREACHABLE. You may still edit the step.")
                               : !p.twin->succeeds ? tr("Twin preview: it expects a failure.")
                                                   : tr("Twin preview: COLLISION on the way."));
        m_twinSummary->setStyleSheet(QStringLiteral("color: #b71c1c; font-weight: bold;"));
        for (const std::string& problem : p.twin->problems()) {
            m_twin->addItem(q(problem));
        }
    }
    const int samples = p.twin ? static_cast<int>(p.twin->path.size()) : 0;
    m_scrub->setEnabled(samples > 0);
    m_replay->setEnabled(samples > 0);
    m_scrub->blockSignals(true);
    m_scrub->setRange(0, std::max(0, samples - 1));
    m_scrub->setValue(0);
    m_scrub->blockSignals(false);
    if (samples > 0) {
        replayPreview();
    } else {
        emit previewCleared();
    }
    for (QAction* a : {m_approve, m_edit, m_skip, m_insert}) {
        a->setEnabled(true);
    }
    setStyleSheet(QStringLiteral("#approvalPanel { background: #fff4d0; }"));
    setAutoFillBackground(true);
}

void ApprovalPanel::clearProposal() {
    m_proposal.reset();
    m_title->setText(tr("No step waits for approval."));
    m_step->setText(QStringLiteral("—"));
    m_subGoal->clear();
    m_findings->clear();
    m_twin->clear();
    m_twinSummary->clear();
    m_replayTimer->stop();
    m_scrub->setEnabled(false);
    m_replay->setEnabled(false);
    for (QAction* a : {m_approve, m_edit, m_skip, m_insert}) {
        a->setEnabled(false);
    }
    setStyleSheet(QString());
    emit previewCleared();
}

bool ApprovalPanel::isReplaying() const {
    return m_replayTimer->isActive();
}

void ApprovalPanel::replayPreview() {
    if (!m_proposal || !m_proposal->twin || m_proposal->twin->path.empty()) {
        return;
    }
    m_scrub->setValue(0);
    emit previewPose(m_proposal->twin->path.front(), !m_proposal->twin->collisions.empty());
    m_replayTimer->start();
}

void ApprovalPanel::decide(Decision::Kind kind, const Action& action, const QString& note) {
    if (!m_proposal) {
        return;
    }
    const int serial = m_proposal->serial;
    Decision d{kind, action, note.toStdString(), false};
    clearProposal();
    emit decided(serial, d);
}

void ApprovalPanel::decideEdit(const Action& action, const QString& note) {
    decide(Decision::Kind::Edit, action, note);
}

void ApprovalPanel::decideInsert(const Action& action, const QString& note) {
    decide(Decision::Kind::Insert, action, note);
}

void ApprovalPanel::openEditor(Decision::Kind kind) {
    if (!m_proposal) {
        return;
    }
    StepEditor editor(m_graph, m_proposal->step,
                      kind == Decision::Kind::Edit
                          ? tr("Edit step %1").arg(m_proposal->index)
                          : tr("Insert a step before step %1").arg(m_proposal->index),
                      this);
    if (editor.exec() == QDialog::Accepted && editor.problem().isEmpty()) {
        decide(kind, editor.action(), editor.note());
    }
}

} // namespace evlm::widgets
