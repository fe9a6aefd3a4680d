#pragma once

// The prompt editor: each module's template with its placeholders highlighted (unknown ones in
// red), the difference from the built-in text, save to the user's prompt folder (the next VLM
// call uses it, even during a run) and reset to the built-in text.

#include <QDialog>

#include <map>

class QLabel;
class QListWidget;
class QPlainTextEdit;
class QTextBrowser;

namespace evlm::widgets {

class PromptEditor : public QDialog {
    Q_OBJECT

public:
    /// `builtIn`: the shipped prompts folder; `user`: the folder whose files override them.
    PromptEditor(QString builtIn, QString user, QWidget* parent = nullptr);

    /// The templates and the placeholders each module fills.
    static const std::map<QString, QStringList>& templates();

    void select(const QString& name);
    QString current() const { return m_current; }
    QPlainTextEdit* editor() const { return m_editor; }
    /// Writes the edited text to the user folder; false with a message shown on failure.
    bool save();
    /// Deletes the user's file: the built-in text applies again.
    void resetToDefault();
    /// The edited text against the built-in one, line by line ("+ " added, "- " removed).
    QString diffText() const;
    bool isOverridden(const QString& name) const;
    QString statusText() const;

private:
    void load();
    void refreshDiff();
    QString builtInText(const QString& name) const;

    QString m_builtIn;
    QString m_user;
    QString m_current;
    QListWidget* m_list;
    QPlainTextEdit* m_editor;
    QTextBrowser* m_diff;
    QLabel* m_status;
};

/// Line diff of two texts (longest common subsequence): "  same", "- removed", "+ added".
QStringList lineDiff(const QStringList& before, const QStringList& after);

} // namespace evlm::widgets
