#include "widgets/resultcells.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

namespace evlm::widgets {

const QVector<QString>& resultColumnKeys() {
    static const QVector<QString> keys = {"table",
                                          "task",
                                          "method",
                                          "ablation",
                                          "trials",
                                          "success_rate",
                                          "interval95[0]",
                                          "interval95[1]",
                                          "paper",
                                          "mean_steps",
                                          "planner_calls",
                                          "validator_calls",
                                          "cost_usd_per_trial",
                                          "wall_s_per_trial"};
    return keys;
}

ResultCells readResultCells(const QByteArray& json) {
    ResultCells out;
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(json, &error);
    if (doc.isNull() || !doc.isObject() || !doc.object().value(QStringLiteral("cells")).isArray()) {
        out.problem = error.error == QJsonParseError::NoError ? QStringLiteral("no cells")
                                                              : error.errorString();
        return out;
    }
    const QJsonObject root = doc.object();
    const QJsonArray cells = root.value(QStringLiteral("cells")).toArray();
    for (const QJsonValue& cell : cells) {
        const QJsonObject c = cell.toObject();
        const QJsonArray interval = c.value(QStringLiteral("interval95")).toArray();
        QVector<QVariant> row;
        for (const QString& key : resultColumnKeys()) {
            const QJsonValue v = key == QLatin1String("interval95[0]")   ? interval.at(0)
                                 : key == QLatin1String("interval95[1]") ? interval.at(1)
                                                                         : c.value(key);
            row.push_back(v.isDouble()   ? QVariant(v.toDouble())
                          : v.isString() ? QVariant(v.toString())
                          : v.isBool()
                              ? QVariant(v.toBool() ? QStringLiteral("yes") : QStringLiteral("no"))
                              : QVariant());
        }
        out.rows.push_back(std::move(row));
    }
    out.missingTrials = root.value(QStringLiteral("missing_trials")).toInt();
    out.settings =
        QString::fromUtf8(QJsonDocument(root.value(QStringLiteral("settings")).toObject())
                              .toJson(QJsonDocument::Compact));
    return out;
}

} // namespace evlm::widgets
