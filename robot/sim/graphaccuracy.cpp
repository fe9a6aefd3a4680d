#include "robot/sim/graphaccuracy.h"

#include "engine/knowledgebase.h"
#include "engine/offline/geometricperception.h"
#include "robot/sim/world.h"

#include <algorithm>
#include <set>
#include <tuple>

namespace evlm::sim {

namespace {

double ratio(int a, int b) {
    return b > 0 ? static_cast<double>(a) / b : 1.0;
}

using EdgeKey = std::tuple<std::string, Relation, std::string>;

EdgeKey keyOf(const SceneEdge& e) {
    const SceneEdge c = canonical(e);
    return {c.from, c.relation, c.to};
}

} // namespace

double GraphAccuracy::Counts::precision() const {
    return ratio(truePositives, truePositives + falsePositives);
}

double GraphAccuracy::Counts::recall() const {
    return ratio(truePositives, truePositives + falseNegatives);
}

double GraphAccuracy::Counts::f1() const {
    const int d = 2 * truePositives + falsePositives + falseNegatives;
    return d > 0 ? 2.0 * truePositives / d : 1.0;
}

void GraphAccuracy::Counts::add(const Counts& o) {
    truePositives += o.truePositives;
    falsePositives += o.falsePositives;
    falseNegatives += o.falseNegatives;
}

GraphAccuracy::Counts GraphAccuracy::nodes() const {
    return {matchedNodes, perceivedNodes - matchedNodes, truthNodes - matchedNodes};
}

GraphAccuracy::Counts GraphAccuracy::allRelations() const {
    Counts all;
    for (const auto& [relation, counts] : relations) {
        all.add(counts);
    }
    return all;
}

void GraphAccuracy::add(const GraphAccuracy& o) {
    truthNodes += o.truthNodes;
    perceivedNodes += o.perceivedNodes;
    matchedNodes += o.matchedNodes;
    categoriesRight += o.categoriesRight;
    colorsRight += o.colorsRight;
    for (const auto& [truth, seen] : o.colorConfusions) {
        for (const auto& [color, count] : seen) {
            colorConfusions[truth][color] += count;
        }
    }
    statesChecked += o.statesChecked;
    statesRight += o.statesRight;
    for (const auto& [relation, counts] : o.relations) {
        relations[relation].add(counts);
    }
}

SceneGraph visibleTruthGraph(const World& world, const SimulatedCamera::Truth& truth,
                             int minPixels) {
    const std::vector<int> pixels = truth.pixelsPerInstance();
    SceneGraph g;
    std::vector<ObjectBox> boxes;
    std::set<std::string> visible;
    for (std::size_t k = 1; k < pixels.size(); ++k) {
        const std::string& id = truth.objectIds[k - 1];
        const Object* o = world.find(id);
        if (!o || pixels[k] < minPixels || o->placement.kind == Placement::Kind::Held) {
            continue;
        }
        SceneNode n;
        n.id = id;
        n.category = o->category;
        n.color = o->color;
        if (o->isOpenable()) {
            n.state = o->open ? PartState::Open : PartState::Closed;
        }
        const Eigen::AlignedBox3d b = world.box(id);
        n.position = Position3{b.center().x(), b.center().y(), b.center().z()};
        g.nodes.push_back(std::move(n));
        boxes.push_back({id, o->category, b.min(), b.max(), o->open});
        visible.insert(id);
    }
    // How things rest: as placed; furniture fixed in place rests where the rules on its true
    // box put it (a dresser on the table).
    const KnowledgeBase& kb = world.knowledge();
    std::vector<SceneEdge> supports;
    const std::vector<SceneEdge> byRule = relationsOfBoxes(boxes, kb);
    for (const ObjectBox& b : boxes) {
        const Object& o = world.get(b.id);
        // What rests on something out of sight (a towel over a toy) rests, as far as the camera
        // can tell, where the rules on its true box put it.
        if ((o.placement.kind == Placement::Kind::On || o.placement.kind == Placement::Kind::In) &&
            visible.count(o.placement.parent)) {
            supports.push_back(
                {b.id, o.placement.kind == Placement::Kind::On ? Relation::On : Relation::Inside,
                 o.placement.parent});
            continue;
        }
        for (const SceneEdge& e : byRule) {
            if (e.from == b.id && (e.relation == Relation::On || e.relation == Relation::Inside)) {
                supports.push_back(e);
            }
        }
    }
    g.edges = relationsOfBoxes(boxes, kb, {}, &supports);
    return g;
}

namespace {

/// Which truth node each instance of the frame shows, and how many pixels each truth node has.
struct TruthPixels {
    std::map<std::uint16_t, std::size_t> truthOfInstance;
    std::vector<int> area;
};

TruthPixels truthPixels(const SceneGraph& truth, const SimulatedCamera::Truth& frame) {
    TruthPixels tp;
    for (std::size_t t = 0; t < truth.nodes.size(); ++t) {
        for (std::size_t k = 0; k < frame.objectIds.size(); ++k) {
            if (frame.objectIds[k] == truth.nodes[t].id) {
                tp.truthOfInstance[static_cast<std::uint16_t>(k + 1)] = t;
            }
        }
    }
    tp.area.assign(truth.nodes.size(), 0);
    for (int y = 0; y < frame.ids.rows; ++y) {
        const auto* row = frame.ids.ptr<std::uint16_t>(y);
        for (int x = 0; x < frame.ids.cols; ++x) {
            if (const auto it = tp.truthOfInstance.find(row[x]); it != tp.truthOfInstance.end()) {
                ++tp.area[it->second];
            }
        }
    }
    return tp;
}

struct Candidate {
    double iou;
    std::size_t perceived;
    std::size_t truth;
};

/// Every pair of a perceived node (by its detection's mask) and a truth node whose masks
/// overlap by at least minIou, the best first.
std::vector<Candidate> candidatePairs(const SceneGraph& perceived,
                                      const std::vector<Detection>& detections,
                                      const SimulatedCamera::Truth& frame, const TruthPixels& tp,
                                      double minIou) {
    std::vector<Candidate> candidates;
    for (std::size_t p = 0; p < perceived.nodes.size(); ++p) {
        const std::string& ref = perceived.nodes[p].mask;
        if (ref.rfind("detection:", 0) != 0) {
            continue;
        }
        std::size_t index = 0;
        try {
            index = std::stoul(ref.substr(10));
        } catch (const std::exception&) {
            continue;
        }
        if (index >= detections.size() || detections[index].mask.size() != frame.ids.size()) {
            continue;
        }
        const cv::Mat& mask = detections[index].mask;
        int area = 0;
        std::map<std::size_t, int> overlap;
        for (int y = 0; y < mask.rows; ++y) {
            const auto* m = mask.ptr<std::uint8_t>(y);
            const auto* ids = frame.ids.ptr<std::uint16_t>(y);
            for (int x = 0; x < mask.cols; ++x) {
                if (!m[x]) {
                    continue;
                }
                ++area;
                if (const auto it = tp.truthOfInstance.find(ids[x]);
                    it != tp.truthOfInstance.end()) {
                    ++overlap[it->second];
                }
            }
        }
        for (const auto& [t, common] : overlap) {
            const double iou = static_cast<double>(common) / (area + tp.area[t] - common);
            if (iou >= minIou) {
                candidates.push_back({iou, p, t});
            }
        }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& x, const Candidate& y) { return x.iou > y.iou; });
    return candidates;
}

/// The relations among matched nodes: each perceived one is true, invented or missed.
void compareEdges(GraphAccuracy& a, const SceneGraph& truth, const SceneGraph& perceived,
                  const std::set<std::string>& matchedTruth) {
    std::set<EdgeKey> truthEdges, perceivedEdges;
    for (const SceneEdge& e : truth.edges) {
        if (matchedTruth.count(e.from) && matchedTruth.count(e.to)) {
            truthEdges.insert(keyOf(e));
        }
    }
    for (const SceneEdge& e : perceived.edges) {
        const auto from = a.truthOf.find(e.from);
        const auto to = a.truthOf.find(e.to);
        if (from != a.truthOf.end() && to != a.truthOf.end()) {
            perceivedEdges.insert(keyOf({from->second, e.relation, to->second}));
        }
    }
    for (const EdgeKey& e : perceivedEdges) {
        auto& c = a.relations[std::get<1>(e)];
        (truthEdges.count(e) ? c.truePositives : c.falsePositives) += 1;
        if (!truthEdges.count(e)) {
            a.inventedEdges.push_back({std::get<0>(e), std::get<1>(e), std::get<2>(e)});
        }
    }
    for (const EdgeKey& e : truthEdges) {
        if (!perceivedEdges.count(e)) {
            a.relations[std::get<1>(e)].falseNegatives += 1;
            a.missedEdges.push_back({std::get<0>(e), std::get<1>(e), std::get<2>(e)});
        }
    }
}

} // namespace

GraphAccuracy compareGraphs(const SceneGraph& truth, const SceneGraph& perceived,
                            const std::vector<Detection>& detections,
                            const SimulatedCamera::Truth& frame, const World& world,
                            double minIou) {
    GraphAccuracy a;
    a.truthNodes = static_cast<int>(truth.nodes.size());
    a.perceivedNodes = static_cast<int>(perceived.nodes.size());
    const TruthPixels tp = truthPixels(truth, frame);
    std::set<std::size_t> usedPerceived, usedTruth;
    std::set<std::string> matchedTruth;
    for (const Candidate& c : candidatePairs(perceived, detections, frame, tp, minIou)) {
        if (usedPerceived.count(c.perceived) || usedTruth.count(c.truth)) {
            continue;
        }
        usedPerceived.insert(c.perceived);
        usedTruth.insert(c.truth);
        const SceneNode& p = perceived.nodes[c.perceived];
        const SceneNode& t = truth.nodes[c.truth];
        matchedTruth.insert(t.id);
        a.truthOf[p.id] = t.id;
        ++a.matchedNodes;
        a.categoriesRight += p.category == t.category ? 1 : 0;
        const auto colors = world.colorsOf(t.id);
        if (std::find(colors.begin(), colors.end(), p.color) != colors.end()) {
            ++a.colorsRight;
        } else {
            ++a.colorConfusions[colors.empty() ? std::string("?") : colors.front()]
                               [p.color.empty() ? std::string("(none)") : p.color];
        }
        if (t.state) {
            ++a.statesChecked;
            a.statesRight += p.state == t.state ? 1 : 0;
        }
    }
    compareEdges(a, truth, perceived, matchedTruth);
    return a;
}

} // namespace evlm::sim
