// Descriptions in goals: "the black bowl at the front", "the top drawer of the dresser",
// grounded against any GoalState (the planner's believed graph, the simulator's true world).

#include "engine/formalgoal.h"
#include "engine/knowledgebase.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

namespace evlm {

bool isDescription(std::string_view arg) {
    return !arg.empty() && arg.front() == '"';
}

namespace {

enum class Place { Front, Back, Left, Right, Top, Bottom, Middle };

struct Described {
    std::string text;                 ///< as written, without the quotes
    std::string category;             ///< a term of the knowledge base
    std::vector<std::string> colours; ///< "black", "dark_green"
    std::vector<Place> places;
    std::string owner; ///< what follows "of", "in" or "on", itself a description
};

const std::set<std::string, std::less<>> kFiller = {
    "the",    "a",        "an",    "at",      "to",      "is",     "that",  "which",
    "one",    "side",     "most",  "part",    "end",     "object", "thing", "very",
    "placed", "standing", "lying", "sitting", "located", "by"};

const std::map<std::string, Place, std::less<>> kPlaces = {
    {"front", Place::Front},   {"nearest", Place::Front},   {"closest", Place::Front},
    {"near", Place::Front},    {"back", Place::Back},       {"behind", Place::Back},
    {"rear", Place::Back},     {"far", Place::Back},        {"farthest", Place::Back},
    {"furthest", Place::Back}, {"left", Place::Left},       {"leftmost", Place::Left},
    {"right", Place::Right},   {"rightmost", Place::Right}, {"top", Place::Top},
    {"upper", Place::Top},     {"highest", Place::Top},     {"uppermost", Place::Top},
    {"bottom", Place::Bottom}, {"lower", Place::Bottom},    {"lowest", Place::Bottom},
    {"middle", Place::Middle}, {"center", Place::Middle},   {"centre", Place::Middle},
    {"central", Place::Middle}};

const std::set<std::string, std::less<>> kColours = {
    "red",    "green", "blue",  "yellow",    "orange",     "purple",
    "brown",  "white", "black", "gray",      "pink",       "beige",
    "silver", "wood",  "cream", "cardboard", "light_blue", "dark_green"};

const char* placeName(Place p) {
    switch (p) {
    case Place::Front:
        return "front";
    case Place::Back:
        return "back";
    case Place::Left:
        return "left";
    case Place::Right:
        return "right";
    case Place::Top:
        return "top";
    case Place::Bottom:
        return "bottom";
    case Place::Middle:
        return "middle";
    }
    return "";
}

std::vector<std::string> wordsOf(std::string_view text) {
    std::vector<std::string> out;
    std::string w;
    for (char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (std::isalnum(u) || c == '_' || c == '-') {
            w += c == '-' ? '_' : static_cast<char>(std::tolower(u));
        } else if (!w.empty()) {
            out.push_back(std::move(w));
            w.clear();
        }
    }
    if (!w.empty()) {
        out.push_back(std::move(w));
    }
    return out;
}

/// The knowledge base's term for a word or a run of words, singular or plural.
std::string termOf(const std::string& joined, const KnowledgeBase& kb) {
    if (kb.knowsTerm(joined)) {
        return joined;
    }
    for (std::size_t cut : {std::size_t{1}, std::size_t{2}}) {
        if (joined.size() > cut + 2) {
            const std::string single = joined.substr(0, joined.size() - cut);
            if ((cut == 1 && joined.back() == 's') || (cut == 2 && joined.ends_with("es"))) {
                if (kb.knowsTerm(single)) {
                    return single;
                }
            }
        }
    }
    return {};
}

Described parse(std::string_view quoted, const KnowledgeBase& kb) {
    Described d;
    d.text = std::string(quoted.substr(1, quoted.size() >= 2 ? quoted.size() - 2 : 0));
    std::vector<std::string> words = wordsOf(d.text);
    // "of", "in", "on", "inside", "from": what follows names the owner, when it names a
    // category; otherwise ("the plate on the right") its words describe the object itself.
    for (std::size_t i = 0; i < words.size(); ++i) {
        const std::string& w = words[i];
        if (w != "of" && w != "in" && w != "on" && w != "inside" && w != "from" && w != "under") {
            continue;
        }
        std::string rest;
        bool named = false;
        for (std::size_t j = i + 1; j < words.size(); ++j) {
            rest += (rest.empty() ? "" : " ") + words[j];
            named = named || !termOf(words[j], kb).empty() ||
                    (j + 1 < words.size() && !termOf(words[j] + "_" + words[j + 1], kb).empty());
        }
        if (named) {
            d.owner = "\"" + rest + "\"";
            words.resize(i);
        } else {
            words.erase(words.begin() + static_cast<std::ptrdiff_t>(i));
            --i;
        }
        break;
    }
    std::vector<std::string> unknown;
    for (std::size_t i = 0; i < words.size(); ++i) {
        const std::string& w = words[i];
        if (kFiller.count(w) || w == "of" || w == "in" || w == "on") {
            continue;
        }
        if ((w == "dark" || w == "light") && i + 1 < words.size() &&
            kColours.count(w + "_" + words[i + 1])) {
            d.colours.push_back(w + "_" + words[i + 1]);
            ++i;
            continue;
        }
        if (kColours.count(w) || w == "grey") {
            d.colours.push_back(w == "grey" ? "gray" : w);
            continue;
        }
        if (auto p = kPlaces.find(w); p != kPlaces.end()) {
            d.places.push_back(p->second);
            continue;
        }
        // The longest run of words the knowledge base knows ("wine bottle", "moka pot"); the
        // last one named is the noun, earlier ones qualify it ("fruit bowl" is a bowl).
        std::string term;
        std::size_t used = 0;
        for (std::size_t n = std::min<std::size_t>(3, words.size() - i); n >= 1 && term.empty();
             --n) {
            std::string joined = words[i];
            for (std::size_t k = 1; k < n; ++k) {
                joined += "_" + words[i + k];
            }
            term = termOf(joined, kb);
            used = n;
        }
        if (!term.empty()) {
            d.category = term;
            i += used - 1;
            continue;
        }
        unknown.push_back(w);
    }
    if (!unknown.empty()) {
        std::string list;
        for (const auto& u : unknown) {
            list += (list.empty() ? "" : ", ") + u;
        }
        throw std::invalid_argument(
            "the description \"" + d.text +
            "\" has words that name no category, colour or place: " + list +
            "; describe an object by its category (a term of the knowledge base), its colour "
            "and place words (front, back, left, right, top, bottom, middle), as in \"the black "
            "bowl at the front\"");
    }
    if (d.category.empty() && !d.colours.empty() && kb.knowsTerm(d.colours.back())) {
        d.category = d.colours.back(); // "the orange": the fruit, not a colour
        d.colours.pop_back();
    }
    if (d.category.empty()) {
        throw std::invalid_argument("the description \"" + d.text +
                                    "\" names no category of the knowledge base; say what the "
                                    "object is, as in \"the black bowl at the front\"");
    }
    return d;
}

bool colourMatches(const std::string& wanted, const std::vector<std::string>& has) {
    for (const auto& c : has) {
        if (c == wanted) {
            return true;
        }
        // "green" is said of a dark_green one, "blue" of a light_blue one.
        const auto at = c.find(wanted);
        if (at != std::string::npos && (at == 0 || c[at - 1] == '_') &&
            (at + wanted.size() == c.size() || c[at + wanted.size()] == '_')) {
            return true;
        }
    }
    return false;
}

/// Colours a camera may call another under light and shade: a white bowl seen as gray. Used
/// only when no object has the colour itself.
bool colourNearly(const std::string& wanted, const std::vector<std::string>& has) {
    static const std::map<std::string, std::vector<std::string>, std::less<>> kNear = {
        {"white", {"gray", "silver", "cream"}}, {"gray", {"silver", "white"}},
        {"silver", {"gray", "white"}},          {"cream", {"white", "beige"}},
        {"beige", {"cream", "wood"}},           {"brown", {"wood"}},
        {"wood", {"brown", "beige"}},
    };
    if (colourMatches(wanted, has)) {
        return true;
    }
    const auto it = kNear.find(wanted);
    return it != kNear.end() && std::any_of(it->second.begin(), it->second.end(),
                                            [&](const auto& c) { return colourMatches(c, has); });
}

std::string listed(const std::vector<std::string>& ids, const char* last = " and ") {
    std::string out;
    for (std::size_t i = 0; i < ids.size(); ++i) {
        out += (i == 0 ? "" : i + 1 == ids.size() ? last : ", ") + ids[i];
    }
    return out;
}

std::string resolveAt(std::string_view description, const GoalState& state, const KnowledgeBase& kb,
                      int depth);

} // namespace

bool describesByPlace(std::string_view description, const KnowledgeBase& kb) {
    try {
        const Described d = parse(description, kb);
        // Furniture and its parts (the top drawer, the left cabinet) stand in plain view: no
        // container or cover hides one, so nothing unexplored can be the one meant.
        if (kb.isA(d.category, "furniture") || kb.isA(d.category, "furniture_part")) {
            return false;
        }
        return !d.places.empty() || (!d.owner.empty() && describesByPlace(d.owner, kb));
    } catch (const std::invalid_argument&) {
        return false;
    }
}

bool namesAPlace(std::string_view description, const KnowledgeBase& kb) {
    try {
        return !parse(description, kb).places.empty();
    } catch (const std::invalid_argument&) {
        return false;
    }
}

std::string resolveDescription(std::string_view description, const GoalState& state,
                               const KnowledgeBase& kb) {
    return resolveAt(description, state, kb, 0);
}

namespace {

std::string resolveAt(std::string_view description, const GoalState& state, const KnowledgeBase& kb,
                      int depth) {
    const Described d = parse(description, kb);
    if (!d.owner.empty() && depth >= 4) {
        throw std::invalid_argument("the description \"" + d.text +
                                    "\" nests more than four \"of\"s; name the object more "
                                    "simply");
    }
    std::vector<std::string> candidates;
    for (const auto& id : state.objectIds()) {
        if (kb.isA(state.categoryOf(id), d.category)) {
            candidates.push_back(id);
        }
    }
    const std::vector<std::string> ofCategory = candidates;
    auto byColour = [&](bool nearly) {
        std::vector<std::string> out = ofCategory;
        std::erase_if(out, [&](const std::string& id) {
            const auto colours = state.colorsOf(id);
            return std::any_of(d.colours.begin(), d.colours.end(), [&](const std::string& c) {
                return !(nearly ? colourNearly(c, colours) : colourMatches(c, colours));
            });
        });
        return out;
    };
    candidates = byColour(false);
    if (candidates.empty() && !d.colours.empty()) {
        candidates = byColour(true); // none is white, but one the camera calls gray may be
    }
    if (!d.owner.empty()) {
        const std::string owner = resolveAt(d.owner, state, kb, depth + 1);
        std::erase_if(candidates,
                      [&](const std::string& id) { return !state.belongsTo(id, owner); });
    }
    const std::string quoted = "\"" + d.text + "\"";
    for (Place place : d.places) {
        if (candidates.size() <= 1) {
            break;
        }
        std::vector<std::pair<double, std::string>> at;
        for (const auto& id : candidates) {
            const auto p = state.positionOf(id);
            if (!p) {
                throw DescriptionError(true, quoted + " could be " + listed(candidates, " or ") +
                                                 ": the place of " + id + " is not known");
            }
            double v = 0;
            switch (place) {
            case Place::Front:
                v = (*p)[0];
                break;
            case Place::Back:
                v = -(*p)[0];
                break;
            case Place::Left:
                v = -(*p)[1];
                break;
            case Place::Right:
                v = (*p)[1];
                break;
            case Place::Top:
                v = -(*p)[2];
                break;
            case Place::Bottom:
                v = (*p)[2];
                break;
            case Place::Middle: {
                // Along the axis the candidates spread over most (a stack of drawers: height;
                // a row of cups: across the table).
                double spread[3] = {0, 0, 0};
                for (int axis = 0; axis < 3; ++axis) {
                    double lo = 1e9, hi = -1e9;
                    for (const auto& other : candidates) {
                        const auto q = state.positionOf(other);
                        lo = std::min(lo, q ? (*q)[static_cast<std::size_t>(axis)] : 0.0);
                        hi = std::max(hi, q ? (*q)[static_cast<std::size_t>(axis)] : 0.0);
                    }
                    spread[axis] = hi - lo;
                }
                const auto axis = static_cast<std::size_t>(
                    std::max_element(std::begin(spread), std::end(spread)) - std::begin(spread));
                v = (*p)[axis];
                break;
            }
            }
            at.emplace_back(v, id);
        }
        std::sort(at.begin(), at.end());
        if (place == Place::Middle) {
            if (at.size() % 2 == 0) {
                throw DescriptionError(true, quoted + ": of " + std::to_string(at.size()) + " (" +
                                                 listed(candidates) +
                                                 ") none is in the middle; say which by "
                                                 "another place word");
            }
            candidates = {at[at.size() / 2].second};
            continue;
        }
        // The one most at that place, clearly (2 cm) ahead of the next.
        if (at[1].first - at[0].first < 0.02) {
            throw DescriptionError(true, quoted + ": " + at[0].second + " and " + at[1].second +
                                             " are as far to the " + placeName(place) +
                                             "; say which by colour or another place word");
        }
        candidates = {at[0].second};
    }
    if (candidates.empty()) {
        std::string seen = ofCategory.empty() ? std::string("no ") + d.category + " at all"
                                              : "of " + d.category + ": " + listed(ofCategory);
        throw DescriptionError(false, "no object matches " + quoted + " (" + seen + ")");
    }
    if (candidates.size() > 1) {
        throw DescriptionError(true, quoted + " could be " + listed(candidates, " or ") +
                                         "; say which by colour or place (front, back, left, "
                                         "right, top, bottom, middle)");
    }
    return candidates.front();
}

} // namespace

} // namespace evlm
