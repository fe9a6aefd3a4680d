#include "app/console/dialogs.h"

#include "engine/vlm/promptlibrary.h"
#include "widgets/consolesettings.h"
#include "widgets/mainwindow.h"
#include "widgets/prompteditor.h"
#include "widgets/settingsdialog.h"

#include <QSettings>

namespace evlm::console {

void ConsoleDialogs::editSettings(widgets::MainWindow& window,
                                  const widgets::ConsoleSettings& current,
                                  std::function<void(const widgets::ConsoleSettings&)> apply) {
    // Not modal: Stop (Esc, the toolbar, the approval panel) stays reachable while it is open.
    auto* dialog = new widgets::SettingsDialog(current, &window);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->setModal(false);
    const QString language = current.language;
    QObject::connect(
        dialog, &QDialog::accepted, &window, [&window, dialog, language, apply = std::move(apply)] {
            const widgets::ConsoleSettings s = dialog->settings();
            QSettings store;
            s.save(store);
            apply(s);
            if (s.language != language) {
                window.showHint(tr("The language changes at the next start of the console."));
            } else if (s.backends.usesVlm() && !s.vlmProblem().isEmpty()) {
                window.showError(
                    tr("The VLM modules are chosen but cannot run yet: %1.").arg(s.vlmProblem()));
            }
        });
    dialog->show();
}

void ConsoleDialogs::editPrompts(widgets::MainWindow& window,
                                 const widgets::ConsoleSettings& current) {
    if (current.promptDir.isEmpty()) {
        window.showError(tr("No folder for your prompts is set; choose one in Settings."));
        return;
    }
    // Not modal, as above: prompts are edited while the loop runs, and Stop must stay at hand.
    auto* editor = new widgets::PromptEditor(QString::fromStdString(vlm::builtInPromptDir()),
                                             current.promptDir, &window);
    editor->setAttribute(Qt::WA_DeleteOnClose);
    editor->setModal(false);
    editor->show();
}

} // namespace evlm::console
