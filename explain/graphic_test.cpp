// The episode reader, the sub-graph filter (paper Sec. III-A), the premises, the key frames and
// the refinement template (Sec. III-C), on a hand-built episode (test_episode.h).

#include "explain/graphic.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"
#include "explain/test_episode.h"

namespace cohex::explain {
namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(EpisodeTest, ReadsPlanFailureGraphsAndResolvesArguments) {
  Episode ep = testdata::sample_episode();
  EXPECT_EQ(ep.task, "boil water");
  ASSERT_EQ(ep.plan.size(), 6u);
  EXPECT_EQ(ep.failure_step, 4);
  ASSERT_EQ(ep.after.size(), 5u);
  EXPECT_TRUE(ep.plan[4].executed);
  EXPECT_FALSE(ep.plan[5].executed);
  // "resolved" wins over the written bare type; without it the type resolves to its node.
  EXPECT_EQ(ep.plan[3].arguments, (std::vector<std::string>{"Pot", "StoveBurner-1"}));
  EXPECT_EQ(ep.plan[4].arguments, (std::vector<std::string>{"Pot"}));
  EXPECT_EQ(ep.after[1].held(), "Pot");
}

void expect_error(const Json& doc, const std::string& part) {
  try {
    parse_episode(doc, "f.json: episode 2");
    ADD_FAILURE() << "no error; expected one naming " << part;
  } catch (const UserError& e) {
    std::string what = e.what();
    EXPECT_NE(what.find("f.json: episode 2"), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

TEST(EpisodeTest, ErrorsNameTheEpisodeAndTheField) {
  Json doc = testdata::episode();
  Json d = doc;
  d.erase("explanation");
  expect_error(d, "\"explanation\"");
  d = doc;
  d["failure_step"] = -1;
  expect_error(d, "did not fail");
  d = doc;
  d["failure_step"] = "4";
  expect_error(d, "\"failure_step\" must be an integer");
  d = doc;
  d["observations"][4]["graph"]["edges"][0]["relation"] = "under";
  expect_error(d, "observations[4]: graph.edges[0]: field \"relation\"");
  d = doc;
  d["observations"][2]["graph"]["edges"][0]["target"] = "Table";
  expect_error(d, "names no node");
  d = doc;
  d["plan"][1]["action"] = "(grab, Pot)";
  expect_error(d, "plan[1]: field \"action\"");
  d = doc;
  d["observations"].erase(4);
  expect_error(d, "\"observations\" has 4 scene graphs");
}

TEST(SubGraphTest, KeepsTheArgumentsAndEveryVertexWithAnEdgeToThem) {
  Episode ep = testdata::sample_episode();
  SubGraph sg = observation_subgraph(ep, 4);  // (pick_up, Pot), egg on the pot
  EXPECT_EQ(sg.arguments, (std::vector<std::string>{"Pot"}));
  EXPECT_EQ(sg.nodes,
            (std::vector<std::string>{"RobotGripper", "Pot", "Egg", "StoveBurner-1", "Tomato"}));
  // Bowl and the countertop have no edge to the pot.
  EXPECT_FALSE(contains(sg.nodes, "Bowl"));
  EXPECT_FALSE(contains(sg.nodes, "CounterTop-1"));
  // The egg-on-burner edge joins two neighbours, neither an argument: the paper's filter
  // leaves it out, explain keeps it, in the graph's edge order.
  EXPECT_EQ(sg.sentences, (std::vector<std::string>{
                              "nothing is inside robot gripper", "pot (empty and clean)",
                              "egg (not cracked)", "first stove burner (turned off)",
                              "pot is on top of first stove burner", "egg is on top of pot",
                              "egg is on top of first stove burner", "tomato is beside pot"}));
  ASSERT_EQ(sg.edges.size(), 4u);
  EXPECT_EQ(sg.edges[2].source, "Egg");
  EXPECT_EQ(sg.edges[2].target, "StoveBurner-1");
}

TEST(SubGraphTest, AnEdgeBetweenTwoNeighboursIsShownOneToAnOutsiderIsNot) {
  Json doc = testdata::episode();
  // Step 4 again, with the tomato (a neighbour: beside the pot) left of the bowl (no edge to
  // the pot) and the egg (a neighbour) right of the tomato.
  doc["observations"][4]["graph"]["edges"].push_back(testdata::edge("Egg", "right_of", "Tomato"));
  Episode ep = parse_episode(doc, "t");
  SubGraph sg = observation_subgraph(ep, 4);
  EXPECT_TRUE(contains(sg.sentences, "egg is on the right of tomato"));
  EXPECT_FALSE(contains(sg.sentences, "tomato is on the left of bowl"));
  EXPECT_FALSE(contains(sg.nodes, "Bowl"));
  EXPECT_EQ(sg.edges.size(), 5u);
}

TEST(SubGraphTest, TheGripperAndWhatItCarriedAreArguments) {
  Episode ep = testdata::sample_episode();
  SubGraph held = observation_subgraph(ep, 1);  // pick up pot: the pot is now in the gripper
  EXPECT_EQ(held.held, "Pot");
  EXPECT_EQ(held.sentences.front(), "pot is inside robot gripper");
  ASSERT_EQ(held.edges.size(), 1u);
  EXPECT_EQ(held.edges[0].target, "RobotGripper");
  SubGraph put = observation_subgraph(ep, 3);  // put pot on burner: carried the pot
  EXPECT_EQ(put.arguments, (std::vector<std::string>{"Pot", "StoveBurner-1"}));
  EXPECT_TRUE(contains(put.sentences, "pot is on top of first stove burner"));
  EXPECT_TRUE(contains(put.sentences, "nothing is inside robot gripper"));
}

TEST(PremiseTest, UsesThePaperTemplates) {
  Episode ep = testdata::sample_episode();
  EXPECT_EQ(plan_premise(ep, 1), "To boil water, robot has this plan - move to pot, pick up pot.");
  EXPECT_EQ(observation_premise(ep, 1),
            "Robot attempts to pick up pot. Robot sees pot is inside robot gripper, pot (empty "
            "and clean).");
}

TEST(KeyFrameTest, OnlyStepsThatChangeTheSceneGraph) {
  Episode ep = testdata::sample_episode();
  // Steps 0 (move to pot) and 2 (move to stove burner) change nothing a graph shows.
  EXPECT_EQ(key_frames(ep), (std::vector<int>{1, 3, 4}));
  Json doc = testdata::episode();
  doc["observations"][0]["graph"]["nodes"][1]["states"][0] = "filled with water";
  Episode changed = parse_episode(doc, "t");
  EXPECT_EQ(key_frames(changed), (std::vector<int>{0, 1, 3, 4}));  // a state change counts
}

TEST(TemplateTest, FillsTaskActionAndTime) {
  Episode ep = testdata::sample_episode();
  EXPECT_EQ(template_text(ep, 4),
            "The robot failed to complete boil water because it was unable to perform pick up "
            "pot at 00:27");
  ep.plan[4].time.clear();
  EXPECT_EQ(template_text(ep, 4),
            "The robot failed to complete boil water because it was unable to perform pick up "
            "pot at step 4");
}

}  // namespace
}  // namespace cohex::explain
