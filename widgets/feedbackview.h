#pragma once

// The feedback panel: one row per executed or skipped step (action, the operator's decision,
// the robot's result, the validator's verdict and reason, duration), filtered by text and by
// verdict, and copied as tab-separated text.

#include "engine/taskloop.h"

#include <QWidget>

class QComboBox;
class QLineEdit;
class QSortFilterProxyModel;
class QStandardItemModel;
class QTableView;

namespace evlm::widgets {

class FeedbackView : public QWidget {
    Q_OBJECT

public:
    explicit FeedbackView(QWidget* parent = nullptr);

    void addStep(const evlm::StepRecord& record);
    void clear();

    int rowCount() const;        ///< all rows
    int visibleRowCount() const; ///< rows that pass the filter
    QTableView* table() const { return m_table; }
    void setTextFilter(const QString& text);
    /// "" all, "yes" or "no"
    void setVerdictFilter(const QString& verdict);
    /// The visible rows (all when none is selected) as tab-separated text with a header line;
    /// also put on the clipboard.
    QString copyRows();

private:
    QStandardItemModel* m_model;
    QSortFilterProxyModel* m_filter;
    QTableView* m_table;
    QLineEdit* m_text;
    QComboBox* m_verdict;
};

} // namespace evlm::widgets
