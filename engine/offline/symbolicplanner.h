#pragma once

// Offline dual-stage planner: a symbolic planner over the scene graph, a formal goal and the
// knowledge base. It remembers what earlier frames showed (what a closed drawer holds), judges
// whether information is missing (an object the goal names is unseen, a container or cover whose
// contents could decide the goal is unexplored) and then plans an explore stage that opens the
// candidates and lifts the covers, with a complete stage whose placeholders exploration will
// resolve. It clears objects in front of a target first, closes what it opened, returns no stage
// when the goal holds, and judges the goal impossible once nothing is left to explore.
// It reads only the graph it is given: never the simulator.

#include "engine/belief.h"
#include "engine/formalgoal.h"
#include "engine/modules.h"
#include "engine/offline/grounding.h"

#include <map>
#include <optional>
#include <random>
#include <set>

namespace evlm {

class KnowledgeBase;

inline constexpr int kDefaultMaxRepeatedFailures = 12;
/// A step taken this many times from the same believed state, which the plan then led back to,
/// is a cycle: the planner gives up rather than go round again.
inline constexpr int kCycleLimit = 3;
/// An OPEN failing this many times in a row with nothing seen in front of the part makes the
/// objects just before it suspects (at 50 % injected failures, one OPEN in eight).
inline constexpr int kSuspectAfter = 3;
/// Views of an unnamed doubt after the first that showed it still unnamed, after which it is
/// not looked at again.
inline constexpr int kUnnamedLooks = 2;
/// m: a graspable object this tall may hide another behind it from the camera.
inline constexpr double kOccluderHeight = 0.10;

struct SymbolicPlannerOptions {
    /// Ablation "without the scene graph": the planner sees only an object list (ids and
    /// categories), no relations and no states, so it cannot see obstacles or what is open.
    bool objectListOnly = false;
    /// Ablation "without dual stage and self-reflection": one complete stage, no exploration
    /// reasoning; hidden objects are only found by chance.
    bool singleStage = false;
    /// The same step failing this many times in a row ends the run as gave_up, with the
    /// validator's reason, instead of retrying until the step limit; 0 never gives up. At 50 %
    /// injected failures a step fails 12 times in a row once in 4096 tries.
    int maxRepeatedFailures = kDefaultMaxRepeatedFailures;
    /// Seeds the choice among equally good candidates when the planner must guess (only the
    /// single-stage ablation guesses; the full planner explores instead).
    unsigned seed = 1;
};

/// The closed containers to look into again: each holds a doubt (engine/belief.h) without
/// which the goal holds and with which, under its label or any other a detector may have
/// confused it with, it would not (the milk seen once in the cabinet, missed by the next view:
/// "everything that needs refrigeration is in the fridge" holds only if the milk was a phantom).
/// An unnamed doubt counts while fewer than kUnnamedLooks later views showed it (see
/// unnamedThatDecides()).
std::vector<std::string> lookAgainInto(const std::vector<Doubt>& doubts, const FormalGoal& goal,
                                       const SceneGraph& g, const std::string& held,
                                       const KnowledgeBase& kb);
/// The container of an unnamed doubt (engine/belief.h) that kUnnamedLooks more views showed
/// still unnamed, without which the goal holds and with which, named anything, it may not: the
/// run cannot claim the goal, and no look will tell (the operator must).
std::optional<std::string> unnamedThatDecides(const std::vector<Doubt>& doubts,
                                              const FormalGoal& goal, const SceneGraph& g,
                                              const std::string& held, const KnowledgeBase& kb);

/// A lost doubt (engine/belief.h: it slipped from the gripper on the way and no view has shown
/// it since) without which the goal holds and with which, lying on or in nothing the graph
/// knows, it does not: the run cannot claim the goal until it is found.
std::optional<std::string> lostThatDecides(const std::vector<Doubt>& doubts, const FormalGoal& goal,
                                           const SceneGraph& g, const std::string& held,
                                           const KnowledgeBase& kb);

class SymbolicPlanner : public TaskPlanner {
public:
    /// `knownGoals` maps English goal texts (the scene's own) to formal goals; any other goal
    /// must be given in the formal form itself.
    SymbolicPlanner(const KnowledgeBase& kb, std::map<std::string, FormalGoal> knownGoals,
                    SymbolicPlannerOptions options = {});

    PlannerOutput plan(const PlannerInput& input) override;
    void reset() override;

    /// The formal goal for a goal text, or std::invalid_argument naming the formal form and
    /// the VLM planner.
    FormalGoal resolveGoal(const std::string& text) const;
    FormalGoal namedByCategory(const FormalGoal& goal, const SceneGraph& g, bool hiddenPlaces);

    /// The graph the last plan was made on: the current graph plus remembered objects (inside
    /// containers that are closed now). The plan verifier checks plans against it.
    const SceneGraph& believedGraph() const { return m_believed; }

private:
    /// The plan for the input, without the note on descriptions grounded anew.
    PlannerOutput decide(const PlannerInput& input);
    void remember(const PlannerInput& input);
    /// Counts the same step failing in a row (and gives up at the limit) and the steps that
    /// succeeded from each believed state (the cycle check).
    std::optional<PlannerOutput> tallyFeedback(const PlannerInput& input);
    /// Self-reflection on an OPEN that keeps failing with nothing seen in front of the part:
    /// what stands just before it is suspected of blocking it, and moved aside.
    void suspectWhatBlocksAFailingOpen(const std::string& held);
    /// Whether a closed container or a cover not yet explored could hide what a description
    /// by place means.
    bool hidesUnexplored(const SceneGraph& g) const;
    /// A goal that holds as seen but that an unnamed or a lost doubt could undo.
    std::optional<PlannerOutput> undecidedAsSeen(const SceneGraph& g, const FormalGoal& goal,
                                                 const std::string& held) const;
    /// The goal holds: close what exploration opened, if the goal allows.
    PlannerOutput closingWhatWasOpened(const SceneGraph& g, const FormalGoal& goal,
                                       const std::string& held,
                                       const std::vector<std::string>& toClose) const;
    /// Tall objects not yet moved aside, which may hide an unseen object behind them.
    void lookBehindTallObjects(const SceneGraph& g, const std::string& held,
                               std::vector<std::string>& unexplored) const;
    /// Self-reflection on a GRASP that failed in a drawer seen pulled out part way: what lies in
    /// it may be under the part still in, so the drawer is pulled the rest of the way before the
    /// next GRASP (twice at most a drawer: perception may measure one out all the way short).
    void noticeAGraspInADrawerPartWayOut(const PlannerInput& input);
    /// What could still hide something: closed containers and draped covers not yet explored,
    /// and closed containers holding a doubt that could undo the goal (lookAgainInto()).
    std::vector<std::string> unexploredPlaces(const SceneGraph& g, const FormalGoal& goal,
                                              const std::string& held) const;
    /// A goal that holds as seen but that an unnamed doubt looked at enough could undo: the
    /// run ends without claiming it (unnamedThatDecides()); nullopt otherwise.
    std::optional<PlannerOutput> undecidedByTheUnnamed(const SceneGraph& g, const FormalGoal& goal,
                                                       const std::string& held) const;
    /// The believed state in one line: what rests on or in what, what stands in front of what,
    /// what is open, what is held and what has been explored. Two steps that lead back to the
    /// same line went round a cycle.
    std::string signature(const SceneGraph& g, const std::string& held) const;

    const KnowledgeBase& m_kb;
    std::map<std::string, FormalGoal> m_knownGoals;
    SymbolicPlannerOptions m_options;
    std::set<std::string> m_explored;   ///< containers seen open, covers lifted
    std::set<std::string> m_openedByMe; ///< to close before the task is done
    DescriptionGrounding m_grounding;   ///< the goal's descriptions, grounded
    /// A category the goal names as an object, and the one object of it perception named
    /// otherwise ("plate" -> "plate_white").
    std::map<std::string, std::string> m_namedAs;
    /// Objects suspected of blocking a part that would not open, and the part.
    std::set<std::pair<std::string, std::string>> m_suspects;
    /// Drawers seen part way out to pull the rest of the way, and how often each was so pulled.
    std::set<std::string> m_pullFurther;
    std::map<std::string, int> m_pulledFurther;
    /// Steps that succeeded from each believed state (by signature), and how often.
    std::map<std::string, std::map<std::string, int>> m_taken;
    std::string m_lastSignature;       ///< the state the last plan was made in
    std::optional<Action> m_lastFirst; ///< and the step it proposed first
    std::optional<Action> m_failing;   ///< the step that failed last, and how often in a row
    int m_failures = 0;
    std::vector<SceneEdge> m_selfEdges; ///< object-list ablation: what its own steps placed
    std::map<std::string, PartState> m_selfStates; ///< object-list ablation: what it opened
    std::mt19937 m_rng;                            ///< single-stage ablation: its guesses
    Belief m_belief; ///< what earlier frames showed, kept while nothing says it moved
    SceneGraph m_believed;
};

} // namespace evlm
