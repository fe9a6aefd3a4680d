#include "engine/vlm/vlmperception.h"

#include "engine/vlm/annotatedview.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <set>
#include <stdexcept>

namespace evlm::vlm {

VlmPerception::VlmPerception(VlmSession& session, const KnowledgeBase& kb)
    : m_session(session)
    , m_geometry(kb) {}

std::string detectionSummary(const SceneGraph& measured, const std::vector<Detection>& detections) {
    const auto ids = idsByDetection(measured, detections.size());
    std::string out;
    for (std::size_t i = 0; i < detections.size(); ++i) {
        const SceneNode* n = measured.node(ids[i]);
        if (!n) {
            continue; // no depth: it could not be placed, so it is not offered
        }
        const auto& d = detections[i];
        char line[320];
        std::snprintf(line, sizeof line, "- %s: detected as \"%s\" (score %.2f), box %d,%d %dx%d",
                      n->id.c_str(), d.label.c_str(), d.score, d.box.x, d.box.y, d.box.width,
                      d.box.height);
        out += line;
        if (n->position) {
            std::snprintf(line, sizeof line, ", centre %.2f %.2f %.2f", n->position->x,
                          n->position->y, n->position->z);
            out += line;
        }
        if (n->size) {
            out += ", size " + sizeText(*n->size);
        }
        out += "\n";
    }
    return out.empty() ? "(nothing detected)\n" : out;
}

std::string readPerceptionAnswer(const std::string& answer, const SceneGraph& measured,
                                 SceneGraph& graph) {
    const auto j = nlohmann::json::parse(answer, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
        return "the answer is not a JSON object";
    }
    if (!j.contains("objects") || !j["objects"].is_array()) {
        return "\"objects\" must be a list with one entry per detected object";
    }
    if (j.contains("relations") && !j["relations"].is_array()) {
        return "\"relations\" must be a list";
    }
    graph = {};
    std::set<std::string> seen;
    for (std::size_t i = 0; i < j["objects"].size(); ++i) {
        const auto& o = j["objects"][i];
        const std::string where = "objects[" + std::to_string(i) + "]";
        if (!o.is_object() || !o.contains("id") || !o["id"].is_string()) {
            return where + " has no id";
        }
        const std::string id = o["id"].get<std::string>();
        const SceneNode* m = measured.node(id);
        if (!m) {
            return where + " names \"" + id + "\", which is not one of the detected objects";
        }
        if (!seen.insert(id).second) {
            return "\"" + id + "\" is described twice";
        }
        SceneNode n = *m;
        if (o.contains("category") && o["category"].is_string() &&
            isValidObjectId(o["category"].get<std::string>())) {
            n.category = o["category"].get<std::string>();
        } else {
            return where + " (\"" + id + "\") needs a category of one lower-case word";
        }
        if (o.contains("color") && o["color"].is_string()) {
            n.color = o["color"].get<std::string>();
        }
        n.state.reset();
        if (o.contains("state") && o["state"].is_string()) {
            n.state = partStateFromString(o["state"].get<std::string>());
            if (!n.state) {
                return where + " (\"" + id + "\") has state \"" + o["state"].get<std::string>() +
                       "\"; use open, closed or null";
            }
        }
        if (o.contains("attributes") && o["attributes"].is_array()) {
            for (const auto& a : o["attributes"]) {
                if (a.is_object() && a.contains("key") && a["key"].is_string() &&
                    a.contains("value") && a["value"].is_string()) {
                    n.attributes[a["key"].get<std::string>()] = a["value"].get<std::string>();
                }
            }
            takeTypedAttributes(n); // the VLM's size, as it wrote it, over the measured one
        }
        graph.nodes.push_back(std::move(n));
    }
    for (const auto& m : measured.nodes) {
        if (!seen.count(m.id)) {
            return "\"" + m.id + "\" was detected but is missing from \"objects\"";
        }
    }
    std::set<std::tuple<std::string, int, std::string>> facts;
    if (j.contains("relations") && !j["relations"].is_array() && !j["relations"].is_null()) {
        return "\"relations\" must be a list";
    }
    const auto relations = j.contains("relations") && j["relations"].is_array()
                               ? j["relations"]
                               : nlohmann::json::array();
    for (std::size_t i = 0; i < relations.size(); ++i) {
        const auto& r = relations[i];
        const std::string where = "relations[" + std::to_string(i) + "]";
        if (!r.is_object() || !r.contains("from") || !r["from"].is_string() || !r.contains("to") ||
            !r["to"].is_string() || !r.contains("relation") || !r["relation"].is_string()) {
            return where + " needs from, relation and to";
        }
        const auto relation = relationFromString(r["relation"].get<std::string>());
        if (!relation) {
            return where + " has the relation \"" + r["relation"].get<std::string>() +
                   "\"; use above, below, left, right, front, behind, inside or on";
        }
        SceneEdge e{r["from"].get<std::string>(), *relation, r["to"].get<std::string>()};
        for (const std::string* id : {&e.from, &e.to}) {
            if (!seen.count(*id)) {
                return where + " names \"" + *id + "\", which is not one of the detected objects";
            }
        }
        if (e.from == e.to) {
            return where + " relates \"" + e.from + "\" to itself";
        }
        const SceneEdge c = canonical(e);
        if (facts.insert({c.from, static_cast<int>(c.relation), c.to}).second) {
            graph.edges.push_back(e);
        }
    }
    return {};
}

SceneGraph VlmPerception::perceive(const Frame& frame, const std::vector<Detection>& detections,
                                   const std::string& goal) {
    const SceneGraph measured = m_geometry.perceive(frame, detections, goal);
    if (measured.nodes.empty()) {
        return measured; // nothing to ask about
    }
    const auto image = pngPart(
        annotateDetections(frame.rgb, detections, idsByDetection(measured, detections.size())));
    SceneGraph graph;
    m_session.ask(
        "perception", {{"goal", goal}, {"detections", detectionSummary(measured, detections)}},
        {image},
        [&](const std::string& answer) { return readPerceptionAnswer(answer, measured, graph); });
    return graph;
}

} // namespace evlm::vlm
