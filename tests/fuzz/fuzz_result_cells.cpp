// The results window's reader of a bench folder's tables.json on arbitrary bytes: it answers
// with rows or a problem, throws nothing, and every row has a value per column.

#include "widgets/resultcells.h"

#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const QByteArray json(reinterpret_cast<const char*>(data), static_cast<qsizetype>(size));
    const evlm::widgets::ResultCells cells = evlm::widgets::readResultCells(json);
    if (!cells.problem.isEmpty() && !cells.rows.isEmpty()) {
        std::abort(); // refused, yet rows
    }
    for (const auto& row : cells.rows) {
        if (row.size() != evlm::widgets::resultColumnKeys().size()) {
            std::abort();
        }
    }
    return 0;
}
