#include "engine/action.h"

#include "engine/jsonread_p.h"
#include "engine/scenegraph.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace evlm {

namespace {

std::string upper(std::string_view text) {
    std::string out(text);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return out;
}

std::string_view trim(std::string_view text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
        text.remove_prefix(1);
    }
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
        text.remove_suffix(1);
    }
    return text;
}

constexpr std::string_view kForms = "GRASP <object>, PLACE <object> in|on <target> (optionally "
                                    "followed by left of|right of|in front of|behind <object> "
                                    "or at the <region>), OPEN <object> or CLOSE <object>";

/// The words after a PLACE's target: "left of plate", "in front of bowl", "behind box",
/// "at the front", "at front_left".
PlaceSpot parseSpot(std::string_view whole, const std::vector<std::string>& w) {
    auto is = [&](std::size_t i, std::string_view word) {
        return i < w.size() && upper(w[i]) == upper(word);
    };
    const std::string form =
        "\"" + std::string(whole) +
        "\": after the target comes left of|right of|in front of|behind <object> or at the "
        "<region> (" +
        std::string(kRegionNames) + ")";
    if (is(0, "at")) {
        const std::size_t r = is(1, "the") ? 2 : 1;
        if (w.size() < r + 1 || w.size() > r + 2) {
            throw std::invalid_argument(form);
        }
        // "front_left" or "front left"
        const std::string region = w.size() == r + 2 ? w[r] + "_" + w[r + 1] : w[r];
        if (!isRegionName(region)) {
            throw std::invalid_argument("\"" + std::string(whole) + "\": \"" + region +
                                        "\" is not a region of a surface; use " +
                                        std::string(kRegionNames));
        }
        return PlaceSpot::in(canonicalRegion(region));
    }
    std::optional<Side> side;
    std::size_t next = 0;
    if ((is(0, "left") || is(0, "right")) && is(1, "of")) {
        side = is(0, "left") ? Side::LeftOf : Side::RightOf;
        next = 2;
    } else if (is(0, "in") && is(1, "front") && is(2, "of")) {
        side = Side::InFrontOf;
        next = 3;
    } else if (is(0, "behind")) {
        side = Side::Behind;
        next = 1;
    } else if (w.size() == 2) {
        if (const auto s = sideFromPredicate(w[0])) { // "LeftOf plate"
            side = s;
            next = 1;
        }
    }
    if (!side || w.size() != next + 1) {
        throw std::invalid_argument(form);
    }
    return PlaceSpot::beside(*side, w[next]);
}

} // namespace

std::string_view nameOf(Primitive primitive) {
    switch (primitive) {
    case Primitive::Grasp:
        return "GRASP";
    case Primitive::Place:
        return "PLACE";
    case Primitive::Open:
        return "OPEN";
    case Primitive::Close:
        return "CLOSE";
    }
    return "GRASP";
}

std::optional<Primitive> primitiveFromString(std::string_view text) {
    const std::string key = upper(text);
    for (Primitive p : allPrimitives()) {
        if (nameOf(p) == key) {
            return p;
        }
    }
    return std::nullopt;
}

const std::vector<Primitive>& allPrimitives() {
    static const std::vector<Primitive> all = {Primitive::Grasp, Primitive::Place, Primitive::Open,
                                               Primitive::Close};
    return all;
}

std::string_view nameOf(PlaceRelation relation) {
    return relation == PlaceRelation::In ? "in" : "on";
}

std::optional<PlaceRelation> placeRelationFromString(std::string_view text) {
    const std::string key = upper(text);
    if (key == "IN" || key == "INTO" || key == "INSIDE") {
        return PlaceRelation::In;
    }
    if (key == "ON" || key == "ONTO") {
        return PlaceRelation::On;
    }
    return std::nullopt;
}

std::string ObjectRef::text() const {
    return isPlaceholder() ? "<" + placeholder + ">" : id;
}

std::vector<std::string> Action::problems() const {
    std::vector<std::string> out;
    const std::string name(nameOf(primitive));
    if (object.isEmpty()) {
        out.push_back(name + " needs an object");
    } else if (!object.isPlaceholder() && !isValidObjectId(object.id)) {
        out.push_back("\"" + object.id + "\" is not an object id (one word, such as red_apple)");
    }
    if (primitive == Primitive::Place) {
        if (target.isEmpty()) {
            out.push_back("PLACE needs a target: PLACE <object> in|on <target>");
        } else if (!target.isPlaceholder() && !isValidObjectId(target.id)) {
            out.push_back("\"" + target.id +
                          "\" is not an object id (one word, such as drawer_blue)");
        }
        if (!relation) {
            out.push_back("PLACE needs a relation, in or on");
        }
        if (!object.isEmpty() && object == target) {
            out.push_back("PLACE cannot put " + object.text() + " in or on itself");
        }
        if (spot) {
            if (relation == PlaceRelation::In) {
                out.push_back("a place " + spot->text() +
                              " is a place on a surface: PLACE ... on <target> " + spot->text());
            }
            if (spot->side && !isValidObjectId(spot->anchor)) {
                out.push_back("\"" + spot->anchor +
                              "\" is not an object id (one word, such as plate)");
            } else if (spot->side && !object.isEmpty() && spot->anchor == object.id) {
                out.push_back("PLACE cannot put " + object.text() + " beside itself");
            }
            if (!spot->side && !isRegionName(spot->region)) {
                out.push_back("\"" + spot->region + "\" is not a region of a surface; use " +
                              std::string(kRegionNames));
            }
        }
    } else {
        if (!target.isEmpty()) {
            out.push_back(name + " takes no target; only PLACE does");
        }
        if (relation) {
            out.push_back(name + " takes no relation; only PLACE does");
        }
        if (spot) {
            out.push_back(name + " takes no place; only PLACE does");
        }
    }
    return out;
}

std::string toText(const Action& action) {
    std::string out = std::string(nameOf(action.primitive)) + " " + action.object.text();
    if (action.primitive == Primitive::Place) {
        out += " " + std::string(action.relation ? nameOf(*action.relation) : "in") + " " +
               action.target.text();
        if (action.spot) {
            out += " " + action.spot->text();
        }
    }
    return out;
}

Action parseAction(std::string_view text) {
    const std::string_view whole = trim(text);
    // Words split on spaces, except inside a placeholder's angle brackets.
    std::vector<std::string> words;
    std::string current;
    int depth = 0;
    for (char c : whole) {
        if (c == '<') {
            if (depth > 0) {
                throw std::invalid_argument("\"" + std::string(whole) +
                                            "\": a placeholder cannot hold another '<'");
            }
            ++depth;
        } else if (c == '>') {
            if (depth == 0) {
                throw std::invalid_argument("\"" + std::string(whole) +
                                            "\": '>' without a matching '<'");
            }
            --depth;
        }
        if (depth == 0 && std::isspace(static_cast<unsigned char>(c))) {
            if (!current.empty()) {
                words.push_back(std::move(current));
                current.clear();
            }
        } else {
            current += c;
        }
    }
    if (depth != 0) {
        throw std::invalid_argument("\"" + std::string(whole) +
                                    "\": a placeholder opened with '<' is not closed with '>'");
    }
    if (!current.empty()) {
        words.push_back(std::move(current));
    }
    if (words.empty()) {
        throw std::invalid_argument(std::string("an empty step; write one of ") +
                                    std::string(kForms));
    }
    auto primitive = primitiveFromString(words[0]);
    if (!primitive) {
        throw std::invalid_argument("\"" + std::string(whole) + "\": unknown primitive \"" +
                                    words[0] + "\"; use " + std::string(kForms));
    }
    auto ref = [](const std::string& word) {
        if (word.size() >= 2 && word.front() == '<' && word.back() == '>') {
            return ObjectRef::waiting(
                std::string(trim(std::string_view(word).substr(1, word.size() - 2))));
        }
        return ObjectRef::node(word);
    };
    Action action;
    action.primitive = *primitive;
    const bool place = *primitive == Primitive::Place;
    if ((!place && words.size() != 2) || (place && words.size() < 4)) {
        throw std::invalid_argument(
            "\"" + std::string(whole) + "\": " + words[0] +
            (place ? " takes the form PLACE <object> in|on <target>"
                   : " takes exactly one object: " + upper(words[0]) + " <object>"));
    }
    action.object = ref(words[1]);
    if (place) {
        action.relation = placeRelationFromString(words[2]);
        if (!action.relation) {
            throw std::invalid_argument("\"" + std::string(whole) + "\": \"" + words[2] +
                                        "\" is not a place relation; use in or on");
        }
        action.target = ref(words[3]);
        if (words.size() > 4) {
            action.spot = parseSpot(whole, {words.begin() + 4, words.end()});
        }
    }
    const auto problems = action.problems();
    if (!problems.empty()) {
        throw std::invalid_argument("\"" + std::string(whole) + "\": " + problems.front());
    }
    return action;
}

std::vector<Action> parseActions(std::string_view text) {
    std::vector<Action> out;
    std::size_t start = 0;
    int position = 0;
    while (start <= text.size()) {
        std::size_t end = text.find_first_of(";\n", start);
        if (end == std::string_view::npos) {
            end = text.size();
        }
        const std::string_view part = trim(text.substr(start, end - start));
        if (!part.empty()) {
            ++position;
            try {
                out.push_back(parseAction(part));
            } catch (const std::invalid_argument& e) {
                throw std::invalid_argument("step " + std::to_string(position) + ": " + e.what());
            }
        }
        start = end + 1;
    }
    return out;
}

// --- JSON -------------------------------------------------------------------------------------

using nlohmann::json;

void to_json(json& j, const ObjectRef& ref) {
    if (ref.isPlaceholder()) {
        j = {{"placeholder", ref.placeholder}};
    } else {
        j = ref.id;
    }
}

void to_json(json& j, const Action& a) {
    j = {{"primitive", std::string(nameOf(a.primitive))}, {"object", a.object}};
    if (!a.target.isEmpty()) {
        j["target"] = a.target;
    }
    if (a.relation) {
        j["relation"] = std::string(nameOf(*a.relation));
    }
    if (a.spot) {
        j["spot"] = *a.spot;
    }
}

namespace detail {

ObjectRef readObjectRef(const JsonReader& in) {
    if (in.value().is_string()) {
        const std::string id = in.string();
        if (!isValidObjectId(id)) {
            in.fail("\"" + id +
                    "\" is not an object id: ids are one word (drawer_blue); a description that "
                    "waits for exploration goes in {\"placeholder\": \"...\"}");
        }
        return ObjectRef::node(id);
    }
    if (in.value().is_object()) {
        in.expectObject({"placeholder"});
        const std::string text = in.requiredString("placeholder");
        if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
            in.failAt("placeholder", "is empty; describe what exploration must find");
        }
        if (text.find_first_of("<>") != std::string::npos) {
            in.failAt("placeholder", "must not contain '<' or '>'");
        }
        return ObjectRef::waiting(text);
    }
    in.fail("expected an object id or {\"placeholder\": \"...\"}, found " +
            describeType(in.value()));
}

Action readAction(const JsonReader& in) {
    in.expectObject({"primitive", "object", "target", "relation", "spot"});
    Action a;
    const JsonReader primitive = in.field("primitive");
    const std::string name = primitive.string();
    auto p = primitiveFromString(name);
    if (!p) {
        primitive.fail("unknown primitive \"" + name + "\"; use GRASP, PLACE, OPEN or CLOSE");
    }
    a.primitive = *p;
    a.object = readObjectRef(in.field("object"));
    if (auto t = in.optionalField("target")) {
        if (a.primitive != Primitive::Place) {
            t->fail(name + " takes no target; only PLACE does");
        }
        a.target = readObjectRef(*t);
    }
    if (auto r = in.optionalField("relation")) {
        if (a.primitive != Primitive::Place) {
            r->fail(name + " takes no relation; only PLACE does");
        }
        const std::string text = r->string();
        a.relation = placeRelationFromString(text);
        if (!a.relation) {
            r->fail("unknown place relation \"" + text + "\"; use in or on");
        }
    }
    if (auto s = in.optionalField("spot")) {
        if (a.primitive != Primitive::Place) {
            s->fail(name + " takes no place; only PLACE does");
        }
        a.spot = readPlaceSpot(*s);
    }
    if (a.primitive == Primitive::Place) {
        if (a.spot && a.relation == PlaceRelation::In) {
            in.failAt("spot", "a place " + a.spot->text() +
                                  " is a place on a surface; use "
                                  "\"relation\": \"on\"");
        }
        if (a.spot && a.spot->side && a.object.id == a.spot->anchor) {
            in.failAt("spot", "PLACE cannot put " + a.object.text() + " beside itself");
        }
        if (a.target.isEmpty()) {
            in.failAt("target", "PLACE needs a target: where the held object goes");
        }
        if (!a.relation) {
            in.failAt("relation", "PLACE needs a relation, in or on");
        }
        if (a.object == a.target) {
            in.failAt("target", "PLACE cannot put " + a.object.text() + " in or on itself");
        }
    }
    return a;
}

} // namespace detail

void from_json(const json& j, ObjectRef& ref) {
    ref = detail::readObjectRef(detail::JsonReader(j, ""));
}

void from_json(const json& j, Action& a) {
    a = detail::readAction(detail::JsonReader(j, ""));
}

} // namespace evlm
