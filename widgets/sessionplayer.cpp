#include "widgets/sessionplayer.h"

#include "engine/sessionrecorder.h"
#include "widgets/cameraview.h"
#include "widgets/feedbackview.h"
#include "widgets/graphview.h"
#include "widgets/mainwindow.h"
#include "widgets/planview.h"

#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>

namespace evlm::widgets {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

/// One line for the event list.
QString describe(const nlohmann::json& e) {
    const std::string type = e.value("event", "");
    QString text = QStringLiteral("%1 s  %2").arg(e.value("t", 0.0), 6, 'f', 1).arg(q(type));
    if (type == "executed") {
        text += QStringLiteral(": ") + q(e.value("text", "")) + QStringLiteral(" (") +
                q(e.value("outcome", "")) + QLatin1Char(')');
    } else if (type == "decision") {
        text += QStringLiteral(": ") + q(e.value("decision", ""));
    } else if (type == "finished") {
        text += QStringLiteral(": ") + q(e.value("outcome", "")) + QStringLiteral(" — ") +
                q(e.value("message", ""));
    } else if (type == "vlm_call") {
        text += QStringLiteral(": ") + q(e.value("module", ""));
    } else if (type == "started") {
        text += QStringLiteral(": ") + q(e.value("goal", ""));
    }
    return text;
}

} // namespace

SessionPlayer::SessionPlayer(MainWindow& window, QWidget* parent)
    : QWidget(parent)
    , m_window(window) {
    setObjectName(QStringLiteral("sessionPlayer"));
    auto* layout = new QVBoxLayout(this);
    m_title = new QLabel(tr("No session open. File › Open a recorded session…"));
    m_title->setWordWrap(true);
    layout->addWidget(m_title);
    auto* row = new QHBoxLayout;
    auto* first = new QPushButton(QStringLiteral("|<"));
    auto* back = new QPushButton(QStringLiteral("<"));
    auto* next = new QPushButton(QStringLiteral(">"));
    auto* last = new QPushButton(QStringLiteral(">|"));
    first->setToolTip(tr("The first plan"));
    back->setToolTip(tr("One step back"));
    next->setToolTip(tr("One step on"));
    last->setToolTip(tr("The end of the run"));
    m_slider = new QSlider(Qt::Horizontal);
    m_slider->setEnabled(false);
    row->addWidget(first);
    row->addWidget(back);
    row->addWidget(m_slider, 1);
    row->addWidget(next);
    row->addWidget(last);
    layout->addLayout(row);
    m_where = new QLabel;
    layout->addWidget(m_where);
    m_list = new QListWidget;
    layout->addWidget(m_list, 1);
    connect(m_slider, &QSlider::valueChanged, this, &SessionPlayer::show);
    connect(first, &QPushButton::clicked, this, [this] { show(0); });
    connect(back, &QPushButton::clicked, this, [this] { show(m_position - 1); });
    connect(next, &QPushButton::clicked, this, [this] { show(m_position + 1); });
    connect(last, &QPushButton::clicked, this, [this] { show(positions() - 1); });
}

bool SessionPlayer::open(const QString& folder, QString* error) {
    const QString events = QDir(folder).filePath(QStringLiteral("events.jsonl"));
    if (!QFileInfo::exists(events)) {
        if (error) {
            *error = tr("%1 is not a recorded session: it has no events.jsonl. Sessions are the "
                        "folders the console writes under the sessions folder of the settings.")
                         .arg(folder);
        }
        return false;
    }
    auto read = SessionRecorder::readEvents(folder.toStdString());
    std::vector<std::size_t> stops;
    std::size_t firstPlan = read.size();
    for (std::size_t i = 0; i < read.size(); ++i) {
        const std::string type = read[i].value("event", "");
        if (type == "plan" && firstPlan == read.size()) {
            firstPlan = i;
        }
        if (type == "executed") {
            stops.push_back(i);
        }
    }
    if (read.empty()) {
        if (error) {
            *error = tr("%1 holds no events.").arg(events);
        }
        return false;
    }
    stops.insert(stops.begin(), firstPlan < read.size() ? firstPlan : 0);
    if (read.back().value("event", "") == "finished" ||
        read.back().value("event", "") == "judged") {
        stops.push_back(read.size() - 1);
    }
    m_folder = folder;
    m_events = std::move(read);
    m_stops = std::move(stops);
    m_list->clear();
    for (const auto& e : m_events) {
        m_list->addItem(describe(e));
    }
    m_title->setText(summary());
    m_slider->setEnabled(true);
    m_slider->setRange(0, positions() - 1);
    m_position = -1;
    show(0);
    return true;
}

QString SessionPlayer::summary() const {
    QString goal, outcome, scene;
    for (const auto& e : m_events) {
        const std::string type = e.value("event", "");
        if (type == "started") {
            goal = q(e.value("goal", ""));
        } else if (type == "finished") {
            outcome = q(e.value("outcome", ""));
        } else if (type == "scene") {
            scene = q(e.value("scene", ""));
        }
    }
    return tr("Session %1: %2 — \"%3\", %4")
        .arg(QFileInfo(m_folder).fileName(), scene.isEmpty() ? tr("unknown scene") : scene, goal,
             outcome.isEmpty() ? tr("did not finish (cut short)") : outcome);
}

void SessionPlayer::show(int position) {
    if (m_stops.empty()) {
        return;
    }
    position = std::clamp(position, 0, positions() - 1);
    if (position == m_position) {
        return;
    }
    m_position = position;
    if (m_slider->value() != position) {
        m_slider->setValue(position);
    }
    const std::size_t end = m_stops[static_cast<std::size_t>(position)];
    FeedbackView* feedback = m_window.feedbackView();
    feedback->clear();
    QString frame;
    nlohmann::json frameEvent;
    std::optional<SceneGraph> graph;
    std::optional<PlanSnapshot> plan;
    for (std::size_t i = 0; i <= end && i < m_events.size(); ++i) {
        const auto& e = m_events[i];
        const std::string type = e.value("event", "");
        try {
            if (type == "frame") {
                frame = QDir(m_folder).filePath(q(e.value("file", "")));
                frameEvent = e;
            } else if (type == "graph") {
                graph = e.at("graph").get<SceneGraph>();
            } else if (type == "plan") {
                PlanSnapshot s;
                s.output.plan = e.at("plan").get<DualStagePlan>();
                s.output.impossible = e.value("impossible", false);
                s.output.impossibleReason = e.value("impossible_reason", "");
                plan = s;
            } else if (type == "executed") {
                StepRecord r;
                r.index = e.value("index", 0);
                r.step = e.at("step").get<Action>();
                r.stage =
                    e.value("stage", "") == "explore" ? StageKind::Explore : StageKind::Complete;
                r.decision = e.value("decision", "");
                const std::string outcome = e.value("outcome", "");
                r.result.outcome = outcome == "succeeded" ? PrimitiveOutcome::Succeeded
                                   : outcome == "stopped" ? PrimitiveOutcome::Stopped
                                   : outcome == "fault"   ? PrimitiveOutcome::Fault
                                                          : PrimitiveOutcome::Failed;
                r.result.message = e.value("message", "");
                r.result.seconds = e.value("seconds", 0.0);
                if (e.contains("feedback") && e["feedback"].is_object()) {
                    r.feedback = e["feedback"].get<Feedback>();
                }
                feedback->addStep(r);
            }
        } catch (const std::exception&) {
            // A damaged event is shown in the list but not replayed.
        }
    }
    if (!frame.isEmpty()) {
        std::vector<Detection> boxes;
        for (const auto& d : frameEvent.value("detections", nlohmann::json::array())) {
            const auto b = d.value("box", nlohmann::json::array());
            if (b.size() == 4) {
                boxes.push_back(
                    {d.value("label", ""),
                     d.value("score", 1.0),
                     {b[0].get<int>(), b[1].get<int>(), b[2].get<int>(), b[3].get<int>()},
                     {}});
            }
        }
        m_window.cameraView()->setImage(QImage(frame), boxes);
    }
    if (graph) {
        m_window.graphView()->setGraph(*graph);
        m_window.cameraView()->setGraph(*graph);
    }
    if (plan) {
        m_window.planView()->setPlan(*plan);
    } else {
        m_window.planView()->clear();
    }
    m_list->setCurrentRow(static_cast<int>(end));
    m_where->setText(position == 0 ? tr("Position 0 of %1: the first plan").arg(positions() - 1)
                                   : tr("Position %1 of %2: after step %3")
                                         .arg(position)
                                         .arg(positions() - 1)
                                         .arg(feedback->rowCount()));
}

} // namespace evlm::widgets
