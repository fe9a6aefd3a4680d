#include "widgets/feedbackview.h"

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLineEdit>
#include <QPushButton>
#include <QSortFilterProxyModel>
#include <QStandardItemModel>
#include <QTableView>
#include <QVBoxLayout>

namespace evlm::widgets {

namespace {

enum Column { Index, Stage, Step, Decision, Result, VerdictCol, Reason, Text, Duration, Count };

/// Passes rows whose verdict matches and any of whose cells contains the text.
class FeedbackFilter : public QSortFilterProxyModel {
public:
    using QSortFilterProxyModel::QSortFilterProxyModel;
    QString verdict;
    QString text;
    void refresh() { invalidateFilter(); }

protected:
    bool filterAcceptsRow(int row, const QModelIndex& parent) const override {
        const auto* m = sourceModel();
        if (!verdict.isEmpty() && m->index(row, VerdictCol, parent).data().toString() != verdict) {
            return false;
        }
        if (text.isEmpty()) {
            return true;
        }
        for (int c = 0; c < m->columnCount(); ++c) {
            if (m->index(row, c, parent).data().toString().contains(text, Qt::CaseInsensitive)) {
                return true;
            }
        }
        return false;
    }
};

} // namespace

FeedbackView::FeedbackView(QWidget* parent)
    : QWidget(parent) {
    setObjectName(QStringLiteral("feedbackView"));
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(4, 4, 4, 4);
    auto* bar = new QHBoxLayout;
    m_text = new QLineEdit;
    m_text->setPlaceholderText(tr("Filter: any text (an object, a reason…)"));
    m_text->setClearButtonEnabled(true);
    m_verdict = new QComboBox;
    m_verdict->addItem(tr("All verdicts"), QString());
    m_verdict->addItem(tr("Yes only"), QStringLiteral("yes"));
    m_verdict->addItem(tr("No only"), QStringLiteral("no"));
    auto* copy = new QPushButton(tr("Copy"));
    copy->setToolTip(tr("Copy the selected rows, or all visible rows, as tab-separated text"));
    bar->addWidget(m_text, 1);
    bar->addWidget(m_verdict);
    bar->addWidget(copy);
    layout->addLayout(bar);

    m_model = new QStandardItemModel(0, Count, this);
    m_model->setHorizontalHeaderLabels({tr("#"), tr("Stage"), tr("Step"), tr("Decision"),
                                        tr("Robot"), tr("Verdict"), tr("Reason"), tr("Feedback"),
                                        tr("Seconds")});
    auto* filter = new FeedbackFilter(this);
    filter->setSourceModel(m_model);
    m_filter = filter;
    m_table = new QTableView;
    m_table->setObjectName(QStringLiteral("feedbackTable"));
    m_table->setModel(m_filter);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_table->verticalHeader()->hide();
    QHeaderView* header = m_table->horizontalHeader();
    header->setStretchLastSection(false);
    for (int c : {Index, Stage, Decision, Result, VerdictCol, Reason, Duration}) {
        header->setSectionResizeMode(c, QHeaderView::ResizeToContents);
    }
    header->setSectionResizeMode(Step, QHeaderView::Interactive);
    header->resizeSection(Step, 220);
    header->setSectionResizeMode(Text, QHeaderView::Stretch);
    m_table->setWordWrap(false);
    m_table->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOn); // see PlanView
    layout->addWidget(m_table, 1);
    auto* copyAction = new QAction(tr("Copy"), m_table);
    copyAction->setShortcut(QKeySequence::Copy);
    copyAction->setShortcutContext(Qt::WidgetShortcut);
    m_table->addAction(copyAction);
    connect(copyAction, &QAction::triggered, this, [this] { copyRows(); });
    connect(copy, &QPushButton::clicked, this, [this] { copyRows(); });
    connect(m_text, &QLineEdit::textChanged, this, &FeedbackView::setTextFilter);
    connect(m_verdict, &QComboBox::currentIndexChanged, this,
            [this] { setVerdictFilter(m_verdict->currentData().toString()); });
}

void FeedbackView::addStep(const StepRecord& r) {
    QList<QStandardItem*> row;
    auto cell = [&](const QString& text) {
        auto* item = new QStandardItem(text);
        item->setToolTip(text);
        row << item;
    };
    cell(QString::number(r.index));
    cell(QString::fromStdString(std::string(nameOf(r.stage))));
    cell(QString::fromStdString(toText(r.step)));
    cell(QString::fromUtf8(nameOf(r.decision).data(),
                           static_cast<qsizetype>(nameOf(r.decision).size())));
    cell(QString::fromStdString(std::string(nameOf(r.result.outcome))));
    if (r.feedback) {
        cell(QString::fromStdString(std::string(nameOf(r.feedback->verdict))));
        cell(r.feedback->reason ? QString::fromStdString(std::string(nameOf(*r.feedback->reason)))
                                : QString());
        cell(QString::fromStdString(r.feedback->text));
    } else {
        cell(QString());
        cell(QString());
        cell(QString::fromStdString(r.result.message));
    }
    cell(QString::number(r.result.seconds, 'f', 2));
    const bool no = r.feedback && r.feedback->verdict == Verdict::No;
    if (no) {
        for (auto* item : row) {
            item->setForeground(QColor(180, 30, 30));
        }
    }
    m_model->appendRow(row);
    m_table->scrollToBottom();
}

void FeedbackView::clear() {
    m_model->removeRows(0, m_model->rowCount());
}

int FeedbackView::rowCount() const {
    return m_model->rowCount();
}

int FeedbackView::visibleRowCount() const {
    return m_filter->rowCount();
}

void FeedbackView::setTextFilter(const QString& text) {
    auto* f = static_cast<FeedbackFilter*>(m_filter);
    f->text = text;
    f->refresh();
    if (m_text->text() != text) {
        m_text->setText(text);
    }
}

void FeedbackView::setVerdictFilter(const QString& verdict) {
    auto* f = static_cast<FeedbackFilter*>(m_filter);
    f->verdict = verdict;
    f->refresh();
    const int i = m_verdict->findData(verdict);
    if (i >= 0 && i != m_verdict->currentIndex()) {
        m_verdict->setCurrentIndex(i);
    }
}

QString FeedbackView::copyRows() {
    QList<int> rows;
    for (const auto& index : m_table->selectionModel()->selectedRows()) {
        rows << index.row();
    }
    if (rows.isEmpty()) {
        for (int r = 0; r < m_filter->rowCount(); ++r) {
            rows << r;
        }
    }
    std::sort(rows.begin(), rows.end());
    QStringList lines;
    QStringList header;
    for (int c = 0; c < Count; ++c) {
        header << m_model->horizontalHeaderItem(c)->text();
    }
    lines << header.join(QLatin1Char('\t'));
    for (int r : rows) {
        QStringList cells;
        for (int c = 0; c < Count; ++c) {
            cells << m_filter->index(r, c).data().toString();
        }
        lines << cells.join(QLatin1Char('\t'));
    }
    const QString text = lines.join(QLatin1Char('\n')) + QLatin1Char('\n');
    QApplication::clipboard()->setText(text);
    return text;
}

} // namespace evlm::widgets
