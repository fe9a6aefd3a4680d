#pragma once

// The console's non-modal dialogs (Stop stays at hand while they are open): Settings, whose
// accepted settings are saved and handed on, and the prompt editor.

#include <QCoreApplication>

#include <functional>

namespace evlm::widgets {
class MainWindow;
struct ConsoleSettings;
} // namespace evlm::widgets

namespace evlm::console {

struct ConsoleDialogs {
    Q_DECLARE_TR_FUNCTIONS(ConsoleDialogs)

public:
    /// Settings › on `current`; once accepted the settings are saved to the user's file and
    /// passed to `apply`, and the window says what waits for a restart or cannot run yet.
    static void editSettings(widgets::MainWindow& window, const widgets::ConsoleSettings& current,
                             std::function<void(const widgets::ConsoleSettings&)> apply);
    /// The prompt editor over the built-in prompts and the user's folder of overrides.
    static void editPrompts(widgets::MainWindow& window, const widgets::ConsoleSettings& current);
};

} // namespace evlm::console
