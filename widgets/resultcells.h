#pragma once

// The cells of a `bench tables` folder's tables.json, as the results window shows them: read
// from a file someone else's run wrote, so anything may be in it. Qt Core only; nothing thrown.

#include <QByteArray>
#include <QString>
#include <QVariant>
#include <QVector>

namespace evlm::widgets {

struct ResultCells {
    QString problem; ///< why the file does not read; empty when it does
    /// One row per cell, a value per column of resultColumnKeys(): a number, a text, or an
    /// invalid QVariant for a figure the file does not give.
    QVector<QVector<QVariant>> rows;
    int missingTrials = 0;
    QString settings; ///< the settings object, compact JSON
};

/// The keys of tables.json's cells, in the window's column order ("interval95[0]" and
/// "interval95[1]" for the interval's ends).
const QVector<QString>& resultColumnKeys();

ResultCells readResultCells(const QByteArray& json);

} // namespace evlm::widgets
