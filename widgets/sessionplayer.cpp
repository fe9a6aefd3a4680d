#include "widgets/sessionplayer.h"

#include "engine/session/sessionreader.h"
#include "widgets/consolemodel.h"
#include "widgets/mainwindow.h"

#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace evlm::widgets {

namespace {

QString q(const std::string& s) {
    return QString::fromStdString(s);
}

/// One line for the event list.
QString describe(const session::Event& e) {
    QString text = QStringLiteral("%1 s  %2").arg(e.t, 6, 'f', 1).arg(q(std::string(e.type())));
    if (const auto* x = e.as<session::ExecutedEvent>()) {
        text += QStringLiteral(": ") + q(toText(x->record.step)) + QStringLiteral(" (") +
                q(std::string(nameOf(x->record.result.outcome))) + QLatin1Char(')');
    } else if (const auto* d = e.as<session::DecisionEvent>()) {
        text += QStringLiteral(": ") + q(std::string(nameOf(d->decision.kind)));
    } else if (const auto* f = e.as<session::FinishedEvent>()) {
        text += QStringLiteral(": ") + q(std::string(nameOf(f->result.outcome))) +
                QStringLiteral(" — ") + q(f->result.message);
    } else if (const auto* c = e.as<session::VlmCallEvent>()) {
        text += QStringLiteral(": ") + q(c->call.module);
    } else if (const auto* st = e.as<session::StartedEvent>()) {
        text += QStringLiteral(": ") + q(st->goal);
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
    session::Session recorded;
    try {
        recorded = session::SessionReader::read(folder.toStdString());
    } catch (const session::SessionError& e) {
        if (error) {
            *error = tr("The session cannot be read: %1").arg(q(e.what()));
        }
        return false;
    }
    auto& read = recorded.events;
    std::vector<std::size_t> stops;
    std::size_t firstPlan = read.size();
    for (std::size_t i = 0; i < read.size(); ++i) {
        if (read[i].as<session::PlanEvent>() && firstPlan == read.size()) {
            firstPlan = i;
        }
        if (read[i].as<session::ExecutedEvent>()) {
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
    if (read.back().as<session::FinishedEvent>() || read.back().as<session::JudgedEvent>()) {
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
        if (const auto* st = e.as<session::StartedEvent>()) {
            goal = q(st->goal);
        } else if (const auto* f = e.as<session::FinishedEvent>()) {
            outcome = q(std::string(nameOf(f->result.outcome)));
        } else if (const auto* sc = e.as<session::SceneEvent>()) {
            scene = q(sc->scene);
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
    // The session as it stood then, fed to the console's model as a live run feeds it.
    const session::FrameEvent* frameEvent = nullptr;
    std::optional<SceneGraph> graph;
    std::optional<PlanSnapshot> plan;
    std::vector<StepRecord> history;
    for (std::size_t i = 0; i <= end && i < m_events.size(); ++i) {
        const auto& e = m_events[i];
        if (const auto* f = e.as<session::FrameEvent>()) {
            frameEvent = f;
        } else if (const auto* g = e.as<session::GraphEvent>()) {
            graph = g->graph;
        } else if (const auto* p = e.as<session::PlanEvent>()) {
            plan = PlanSnapshot{p->output, p->findings};
        } else if (const auto* x = e.as<session::ExecutedEvent>()) {
            history.push_back(x->record);
        }
    }
    FrameSnapshot frame;
    bool hasFrame = false;
    if (frameEvent) {
        const std::string base = m_folder.toStdString() + "/";
        const cv::Mat bgr = cv::imread(base + frameEvent->file, cv::IMREAD_COLOR);
        if (!bgr.empty()) {
            cv::cvtColor(bgr, frame.frame.rgb, cv::COLOR_BGR2RGB);
            frame.frame.sequence = frameEvent->sequence;
            hasFrame = true;
            for (const auto& d : frameEvent->detections) {
                cv::Mat mask;
                if (!d.maskFile.empty()) {
                    mask = cv::imread(base + d.maskFile, cv::IMREAD_GRAYSCALE);
                }
                frame.detections.push_back({d.label, d.score, d.box, mask});
            }
        }
    }
    m_window.model()->showRecorded(frame, hasFrame, graph, plan, history);
    m_list->setCurrentRow(static_cast<int>(end));
    m_where->setText(position == 0 ? tr("Position 0 of %1: the first plan").arg(positions() - 1)
                                   : tr("Position %1 of %2: after step %3")
                                         .arg(position)
                                         .arg(positions() - 1)
                                         .arg(history.size()));
}

} // namespace evlm::widgets
