// The scene sub-graph's geometry: boxes that do not overlap, edges that pass
// through no box they do not join and never share an end point, labels on their own edge that
// cover no box and no other label; checked on the hand-built episode, a crowded graph, every
// step of generated episodes of both configs, and on the rendered SVG's rectangles.

#include "explain/layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "explain/render.h"
#include "explain/test_episode.h"
#include "generator/generator.h"
#include "tests/testing.h"

namespace cohex::explain {
namespace {

double distance_to_segment(Point p, Point a, Point b) {
  double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double t = len2 == 0 ? 0 : std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

NodeBox label_box(const EdgeRoute& r) {
  NodeBox b;
  b.id = "label " + r.label;
  b.x = r.lx;
  b.y = r.ly;
  b.w = r.lw;
  b.h = r.lh;
  return b;
}

// Every property the figure promises; `where` names the graph in failures.
void expect_clean(const SceneLayout& lay, const std::string& where) {
  SCOPED_TRACE(where);
  const auto& boxes = lay.boxes;
  for (size_t a = 0; a < boxes.size(); ++a) {
    EXPECT_GE(boxes[a].x, 0);
    EXPECT_GE(boxes[a].y, 0);
    EXPECT_LE(boxes[a].x + boxes[a].w, lay.width + 1e-9);
    EXPECT_LE(boxes[a].y + boxes[a].h, lay.height + 1e-9);
    for (size_t b = a + 1; b < boxes.size(); ++b) {
      EXPECT_FALSE(boxes_overlap(boxes[a], boxes[b])) << boxes[a].id << " / " << boxes[b].id;
    }
  }
  for (size_t k = 0; k < lay.edges.size(); ++k) {
    const EdgeRoute& r = lay.edges[k];
    const std::string name = r.edge.source + " " + r.label + " " + r.edge.target;
    ASSERT_GE(r.path.size(), 2u) << name;
    // The label is tied to its edge: its centre lies on the route.
    Point c{r.lx + r.lw / 2, r.ly + r.lh / 2};
    double d = 1e9;
    for (size_t s = 1; s < r.path.size(); ++s) {
      d = std::min(d, distance_to_segment(c, r.path[s - 1], r.path[s]));
    }
    EXPECT_LT(d, 0.5) << name << ": label off its edge";
    NodeBox label = label_box(r);
    for (const auto& b : boxes) {
      EXPECT_FALSE(boxes_overlap(label, b)) << name << ": label covers " << b.id;
      if (b.id == r.edge.source || b.id == r.edge.target) continue;
      for (size_t s = 1; s < r.path.size(); ++s) {
        EXPECT_FALSE(segment_crosses_box(r.path[s - 1], r.path[s], b))
            << name << ": passes through " << b.id;
      }
    }
    for (size_t o = k + 1; o < lay.edges.size(); ++o) {
      const EdgeRoute& q = lay.edges[o];
      EXPECT_FALSE(boxes_overlap(label, label_box(q))) << name << ": label covers " << q.label;
      // No two routes start or end at the same point (they would read as one arrow).
      for (const Point& p : {r.path.front(), r.path.back()}) {
        for (const Point& other : {q.path.front(), q.path.back()}) {
          EXPECT_GT(std::hypot(p.x - other.x, p.y - other.y), 1.0)
              << name << " and " << q.edge.source << " " << q.label << " " << q.edge.target;
        }
      }
    }
  }
}

TEST(LayoutTest, SegmentsCrossBoxesOnlyThroughTheirInside) {
  NodeBox b;
  b.x = 10;
  b.y = 10;
  b.w = 20;
  b.h = 10;
  EXPECT_TRUE(segment_crosses_box({0, 15}, {40, 15}, b));       // straight through
  EXPECT_TRUE(segment_crosses_box({0, 0}, {40, 30}, b));        // diagonally
  EXPECT_TRUE(segment_crosses_box({15, 12}, {16, 13}, b));      // wholly inside
  EXPECT_FALSE(segment_crosses_box({0, 5}, {40, 5}, b));        // above it
  EXPECT_FALSE(segment_crosses_box({0, 0}, {9, 30}, b));        // beside it
  EXPECT_FALSE(segment_crosses_box({20, 0}, {20, 10}, b));      // ends on its edge
  EXPECT_FALSE(segment_crosses_box({0, 10.5}, {40, 10.5}, b));  // grazes inside the 1 px inset
}

TEST(LayoutTest, BoxesDoNotOverlapAndLayersFollowSupport) {
  Episode ep = testdata::sample_episode();
  for (int step = 0; step <= 4; ++step) {
    SubGraph sg = observation_subgraph(ep, step);
    SceneLayout lay = layout_scene(ep.after[static_cast<size_t>(step)], sg);
    ASSERT_EQ(lay.boxes.size(), sg.nodes.size());
    expect_clean(lay, "sample step " + std::to_string(step));
  }
  // The egg rests on the pot, which rests on the burner: three layers, top down.
  SubGraph sg = observation_subgraph(ep, 4);
  auto boxes = layout_subgraph(ep.after[4], sg);
  auto y_of = [&](const std::string& id) {
    for (const auto& b : boxes) {
      if (b.id == id) return b.y;
    }
    return -1.0;
  };
  EXPECT_LT(y_of("Egg"), y_of("Pot"));
  EXPECT_LT(y_of("Pot"), y_of("StoveBurner-1"));
  auto lines = wrap_text("one two three four five six", 9);
  EXPECT_EQ(lines, (std::vector<std::string>{"one two", "three", "four five", "six"}));
}

// A crowded counter: several objects on one support, one object on two supports (so a route
// must go round a box in the middle row), spatial edges within and across rows and both ways
// between one pair.
TEST(LayoutTest, ACrowdedGraphIsRoutedAroundItsBoxes) {
  SceneGraph g;
  const char* ids[] = {"RobotGripper", "CounterTop-1", "Plate", "Bowl", "Apple",
                       "Bread",        "Knife",        "Mug",   "Fork", "Cup"};
  for (const char* id : ids) g.nodes.push_back({id, std::string(id) + " x", id, {}});
  g.nodes[3].states = {"empty", "clean"};
  auto edge = [](const std::string& s, rules::Relation r, const std::string& t) {
    rules::GraphEdge e;
    e.source = s;
    e.relation = r;
    e.target = t;
    return e;
  };
  using R = rules::Relation;
  g.edges = {edge("Plate", R::kOnTop, "CounterTop-1"), edge("Bowl", R::kOnTop, "CounterTop-1"),
             edge("Knife", R::kOnTop, "CounterTop-1"), edge("Apple", R::kInside, "Bowl"),
             edge("Bread", R::kInside, "Bowl"),        edge("Mug", R::kOnTop, "Plate"),
             edge("Mug", R::kOnTop, "CounterTop-1"),   edge("Fork", R::kOnTop, "Apple"),
             edge("Knife", R::kLeftOf, "Plate"),       edge("Plate", R::kRightOf, "Knife"),
             edge("Cup", R::kBeside, "Bowl"),          edge("Apple", R::kBeside, "Mug"),
             edge("Knife", R::kBeside, "Bread"),       edge("Fork", R::kBeside, "Plate")};
  SubGraph sub;
  sub.arguments = {"Bowl", "Knife"};
  for (const auto& n : g.nodes) sub.nodes.push_back(n.id);
  sub.edges = g.edges;
  SceneLayout lay = layout_scene(g, sub);
  EXPECT_EQ(lay.boxes.size(), sub.nodes.size());
  // "Mug on the counter" is implied by the mug on the plate on the counter, and not drawn.
  EXPECT_EQ(lay.hidden, 1);
  EXPECT_EQ(lay.edges.size(), g.edges.size() - 1);
  expect_clean(lay, "crowded");
}

// Every step of 40 generated episodes per config (the rest of the plan executed after the
// failure, so later steps too).
TEST(LayoutTest, EveryStepOfGeneratedEpisodesIsClean) {
  const auto library =
      generator::read_task_library((testing::source_dir() / "configs" / "tasks").string());
  int graphs = 0, edges = 0;
  for (const char* name : {"paper-cf.json", "all-tasks.json"}) {
    generator::GeneratorConfig c = generator::read_generator_config(
        (testing::source_dir() / "configs" / "datagen" / name).string());
    c.count = 40;
    c.seed = 23;
    generator::GenerationReport rep;
    for (const auto& rec : generator::generate(c, library, nullptr, &rep)) {
      Episode ep = parse_episode(generator::episode_json(rec, true), name);
      for (size_t j = 0; j < ep.after.size(); ++j) {
        SubGraph sg = observation_subgraph(ep, static_cast<int>(j));
        SceneLayout lay = layout_scene(ep.after[j], sg);
        expect_clean(lay, std::string(name) + " " + ep.task_id + " step " + std::to_string(j));
        ++graphs;
        edges += static_cast<int>(lay.edges.size());
        if (HasFailure()) return;  // one broken graph says enough
      }
    }
  }
  EXPECT_GT(graphs, 200);
  EXPECT_GT(2 * edges, graphs);  // not only empty pictures
}

TEST(LayoutTest, BoxLinesSayWhatEmptyMeansAndWhatIsInside) {
  Json doc = testdata::episode();
  // A bowl with slices in it is "empty" of liquid only.
  doc["observations"][4]["graph"]["edges"].push_back(testdata::edge("Tomato", "inside", "Bowl"));
  doc["observations"][4]["graph"]["edges"].push_back(testdata::edge("Egg", "inside", "Bowl"));
  Episode ep = parse_episode(doc, "t");
  SubGraph sg = observation_subgraph(ep, 4);
  EXPECT_EQ(box_lines(ep.after[4], "Bowl", sg),
            (std::vector<std::string>{"no liquid", "holds tomato and egg"}));
  EXPECT_EQ(box_lines(ep.after[4], "Pot", sg), (std::vector<std::string>{"no liquid", "clean"}));
  EXPECT_EQ(box_lines(ep.after[4], "RobotGripper", sg),
            (std::vector<std::string>{"holds nothing"}));
  SubGraph held = observation_subgraph(ep, 1);
  EXPECT_TRUE(box_lines(ep.after[1], "RobotGripper", held).empty());  // the edge says it
}

// The rendered SVG draws the layout: each label's white box (rx 3) clears every node box (rx 6)
// in the file itself, and there is one per edge.
TEST(LayoutTest, TheRenderedSvgsLabelsClearItsBoxes) {
  Episode ep = testdata::sample_episode();
  ExplanationResult r;
  r.failure_step = 4;
  r.base_text = ep.explanation;
  std::string svg = explanation_svg(ep, r);
  // The scene group and what follows it (the timeline's highlighted rows come before).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, std::regex(R"(<g transform="translate\(([\d.]+) )")));
  const std::regex rect(
      R"re(<rect x="([-\d.]+)" y="([-\d.]+)" width="([\d.]+)" height="([\d.]+)" rx="(\d)")re");
  std::vector<NodeBox> nodes, labels;
  const std::string scene = svg.substr(static_cast<size_t>(m.position(0)));
  for (auto it = std::sregex_iterator(scene.begin(), scene.end(), rect);
       it != std::sregex_iterator(); ++it) {
    NodeBox b;
    b.x = std::stod((*it)[1]);
    b.y = std::stod((*it)[2]);
    b.w = std::stod((*it)[3]);
    b.h = std::stod((*it)[4]);
    ((*it)[5] == "3" ? labels : nodes).push_back(b);
  }
  SceneLayout lay = layout_scene(ep.after[4], observation_subgraph(ep, 4));
  EXPECT_EQ(labels.size(), lay.edges.size());
  EXPECT_GE(nodes.size(), lay.boxes.size());  // the legend's swatches are boxes too
  for (const auto& l : labels) {
    for (const auto& b : nodes) EXPECT_FALSE(boxes_overlap(l, b)) << l.x << "," << l.y;
  }
}

}  // namespace
}  // namespace cohex::explain
