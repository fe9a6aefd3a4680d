#include "widgets/prompteditor.h"

#include <QDialogButtonBox>
#include <QDir>
#include <QFile>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QSplitter>
#include <QSyntaxHighlighter>
#include <QTextBrowser>
#include <QVBoxLayout>

namespace evlm::widgets {

namespace {

/// Colours {{placeholders}}: green when the module fills it, red when it does not.
class PlaceholderHighlighter : public QSyntaxHighlighter {
public:
    PlaceholderHighlighter(QTextDocument* doc)
        : QSyntaxHighlighter(doc) {}
    QStringList known;

protected:
    void highlightBlock(const QString& text) override {
        static const QRegularExpression re(QStringLiteral("\\{\\{([^}]*)\\}\\}"));
        for (auto it = re.globalMatch(text); it.hasNext();) {
            const auto m = it.next();
            QTextCharFormat f;
            f.setFontWeight(QFont::Bold);
            f.setForeground(known.contains(m.captured(1)) ? QColor(20, 120, 40)
                                                          : QColor(200, 20, 20));
            if (!known.contains(m.captured(1))) {
                f.setUnderlineStyle(QTextCharFormat::WaveUnderline);
                f.setToolTip(QObject::tr("This module does not fill {{%1}}").arg(m.captured(1)));
            }
            setFormat(static_cast<int>(m.capturedStart()), static_cast<int>(m.capturedLength()), f);
        }
    }
};

QString readAll(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

} // namespace

QStringList lineDiff(const QStringList& a, const QStringList& b) {
    const auto n = a.size();
    const auto m = b.size();
    std::vector<std::vector<int>> lcs(static_cast<std::size_t>(n + 1),
                                      std::vector<int>(static_cast<std::size_t>(m + 1), 0));
    for (auto i = n - 1; i >= 0; --i) {
        for (auto j = m - 1; j >= 0; --j) {
            auto& cell = lcs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
            cell =
                a[i] == b[j]
                    ? lcs[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(j + 1)] + 1
                    : std::max(lcs[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(j)],
                               lcs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j + 1)]);
        }
    }
    QStringList out;
    qsizetype i = 0, j = 0;
    while (i < n || j < m) {
        if (i < n && j < m && a[i] == b[j]) {
            out << QStringLiteral("  ") + a[i];
            ++i;
            ++j;
        } else if (j < m &&
                   (i == n ||
                    lcs[static_cast<std::size_t>(i)][static_cast<std::size_t>(j + 1)] >=
                        lcs[static_cast<std::size_t>(i + 1)][static_cast<std::size_t>(j)])) {
            out << QStringLiteral("+ ") + b[j];
            ++j;
        } else {
            out << QStringLiteral("- ") + a[i];
            ++i;
        }
    }
    return out;
}

const std::map<QString, QStringList>& PromptEditor::templates() {
    static const std::map<QString, QStringList> all = {
        {QStringLiteral("perception"), {"goal", "detections"}},
        {QStringLiteral("planner"),
         {"goal", "held", "feedback", "operator", "graph", "graph_format"}},
        {QStringLiteral("reflection"),
         {"findings", "goal", "held", "plan", "graph", "graph_format"}},
        {QStringLiteral("validator"),
         {"step", "sub_goal", "remaining", "graph_before", "graph_after", "diff", "graph_format"}},
        {QStringLiteral("vila"), {"goal", "held", "history", "operator", "objects"}},
        {QStringLiteral("replanvlm"), {"goal", "held", "previous_plan", "operator", "objects"}},
    };
    return all;
}

PromptEditor::PromptEditor(QString builtIn, QString user, QWidget* parent)
    : QDialog(parent)
    , m_builtIn(std::move(builtIn))
    , m_user(std::move(user)) {
    setObjectName(QStringLiteral("promptEditor"));
    setWindowTitle(tr("Prompts"));
    resize(1100, 720);
    auto* layout = new QVBoxLayout(this);
    auto* split = new QSplitter;
    m_list = new QListWidget;
    for (const auto& [name, placeholders] : templates()) {
        m_list->addItem(name);
    }
    m_list->setMaximumWidth(160);
    m_editor = new QPlainTextEdit;
    m_editor->setObjectName(QStringLiteral("promptText"));
    QFont mono(QStringLiteral("monospace"));
    mono.setStyleHint(QFont::Monospace);
    m_editor->setFont(mono);
    m_editor->setLineWrapMode(QPlainTextEdit::NoWrap);
    new PlaceholderHighlighter(m_editor->document());
    m_diff = new QTextBrowser;
    m_diff->setObjectName(QStringLiteral("promptDiff"));
    m_diff->setFont(mono);
    split->addWidget(m_list);
    split->addWidget(m_editor);
    split->addWidget(m_diff);
    split->setStretchFactor(1, 3);
    split->setStretchFactor(2, 2);
    layout->addWidget(split, 1);
    m_status = new QLabel;
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close);
    QPushButton* saveButton = buttons->addButton(tr("Save"), QDialogButtonBox::ApplyRole);
    QPushButton* reset = buttons->addButton(tr("Reset to default"), QDialogButtonBox::ResetRole);
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(saveButton, &QPushButton::clicked, this, [this] { save(); });
    connect(reset, &QPushButton::clicked, this, &PromptEditor::resetToDefault);
    connect(m_list, &QListWidget::currentTextChanged, this, &PromptEditor::select);
    connect(m_editor, &QPlainTextEdit::textChanged, this, &PromptEditor::refreshDiff);
    m_list->setCurrentRow(0);
}

QString PromptEditor::builtInText(const QString& name) const {
    return readAll(QDir(m_builtIn).filePath(name + QStringLiteral(".txt")));
}

bool PromptEditor::isOverridden(const QString& name) const {
    return !m_user.isEmpty() && QFile::exists(QDir(m_user).filePath(name + QStringLiteral(".txt")));
}

void PromptEditor::select(const QString& name) {
    if (name.isEmpty() || !templates().count(name)) {
        return;
    }
    m_current = name;
    const auto items = m_list->findItems(name, Qt::MatchExactly);
    if (!items.isEmpty() && m_list->currentItem() != items.front()) {
        m_list->setCurrentItem(items.front());
    }
    load();
}

void PromptEditor::load() {
    auto* h = m_editor->document()->findChild<PlaceholderHighlighter*>();
    if (h) {
        h->known = templates().at(m_current);
    }
    const QString text = isOverridden(m_current)
                             ? readAll(QDir(m_user).filePath(m_current + QStringLiteral(".txt")))
                             : builtInText(m_current);
    m_editor->setPlainText(text);
    if (h) {
        h->rehighlight();
    }
    refreshDiff();
}

QString PromptEditor::diffText() const {
    const QStringList diff = lineDiff(builtInText(m_current).split(QLatin1Char('\n')),
                                      m_editor->toPlainText().split(QLatin1Char('\n')));
    QStringList changed;
    for (const QString& line : diff) {
        if (!line.startsWith(QLatin1String("  "))) {
            changed << line;
        }
    }
    return changed.join(QLatin1Char('\n'));
}

QString PromptEditor::statusText() const {
    return m_status->text();
}

void PromptEditor::refreshDiff() {
    const QStringList diff = lineDiff(builtInText(m_current).split(QLatin1Char('\n')),
                                      m_editor->toPlainText().split(QLatin1Char('\n')));
    QString html = QStringLiteral("<pre>");
    bool any = false;
    for (const QString& line : diff) {
        const QString escaped = line.toHtmlEscaped();
        if (line.startsWith(QLatin1String("+ "))) {
            html += QStringLiteral("<span style='background:#d8f5d8'>") + escaped +
                    QStringLiteral("</span>\n");
            any = true;
        } else if (line.startsWith(QLatin1String("- "))) {
            html += QStringLiteral("<span style='background:#f8d8d8'>") + escaped +
                    QStringLiteral("</span>\n");
            any = true;
        } else {
            html +=
                QStringLiteral("<span style='color:#888'>") + escaped + QStringLiteral("</span>\n");
        }
    }
    m_diff->setHtml(html + QStringLiteral("</pre>"));
    QStringList unknown;
    static const QRegularExpression re(QStringLiteral("\\{\\{([^}]*)\\}\\}"));
    for (auto it = re.globalMatch(m_editor->toPlainText()); it.hasNext();) {
        const QString key = it.next().captured(1);
        if (!templates().at(m_current).contains(key) && !unknown.contains(key)) {
            unknown << key;
        }
    }
    QString status = isOverridden(m_current) ? tr("%1: your version, in %2.").arg(m_current, m_user)
                                             : tr("%1: the built-in text.").arg(m_current);
    if (any) {
        status += QLatin1Char(' ') + tr("Differs from the built-in text (right).");
    }
    if (!unknown.isEmpty()) {
        status += QLatin1Char(' ') + tr("Unknown placeholders: %1 — the module cannot fill them "
                                        "and the call would fail; it fills %2.")
                                         .arg(unknown.join(QStringLiteral(", ")),
                                              templates().at(m_current).join(QStringLiteral(", ")));
    }
    m_status->setText(status);
}

bool PromptEditor::save() {
    if (m_user.isEmpty()) {
        QMessageBox::warning(this, tr("Prompts"),
                             tr("No folder for your prompts is set; choose one in Settings."));
        return false;
    }
    QDir().mkpath(m_user);
    QFile f(QDir(m_user).filePath(m_current + QStringLiteral(".txt")));
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate) ||
        f.write(m_editor->toPlainText().toUtf8()) < 0) {
        QMessageBox::warning(this, tr("Prompts"),
                             tr("%1 could not be written: %2. Nothing was changed.")
                                 .arg(f.fileName(), f.errorString()));
        return false;
    }
    f.close();
    refreshDiff();
    m_status->setText(m_status->text() + QLatin1Char(' ') +
                      tr("Saved; the next %1 call uses it.").arg(m_current));
    return true;
}

void PromptEditor::resetToDefault() {
    if (isOverridden(m_current)) {
        QFile::remove(QDir(m_user).filePath(m_current + QStringLiteral(".txt")));
    }
    load();
}

} // namespace evlm::widgets
