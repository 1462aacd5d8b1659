// The web view's HTTP endpoints on loopback, without DDS: the page and Chart.js, the runs table and a run's series
// (live and stored), the event stream, the campaigns, and bad input: unknown run, malformed query, oversized
// request, missing or wrong token, controls off.
#include "web/web_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "optimizer/output/campaign_store.hpp"
#include "tests/support/test_files.hpp"

namespace pma::web {
namespace {

using testing_support::TempDir;

std::shared_ptr<LiveRuns> one_live_run() {
  auto live = std::make_shared<LiveRuns>();
  live->start({"r1", "lockstep", "s", 2, 0.01, 100, {1.0, 0.5}});
  const std::vector<double> xi{0.5, 0.25}, ref{0.5, 0.0}, d{0.0, 1.0};
  for (std::int64_t k = 0; k <= 10; ++k) live->add_row("r1", k, xi, ref, k >= 4 && k <= 6 ? d : std::vector<double>{});
  return live;
}

struct Served {
  explicit Served(WebOptions options, std::shared_ptr<const LiveRuns> live = one_live_run())
      : server(std::move(options), std::move(live)), client("127.0.0.1", server.port()) {
    client.set_read_timeout(5, 0);
    client.set_connection_timeout(5, 0);
  }
  WebServer server;
  httplib::Client client;
};

nlohmann::json body_of(const httplib::Result& r) { return nlohmann::json::parse(r->body); }

TEST(WebServer, ServesThePageChartJsAndTheConfig) {
  Served s({});
  auto page = s.client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<script src=\"/chart.js\"></script>"), std::string::npos);
  auto chart = s.client.Get("/chart.js");
  ASSERT_TRUE(chart);
  if (std::filesystem::exists("/usr/share/javascript/chart.js/chart.min.js")) {
    EXPECT_EQ(chart->status, 200);
    EXPECT_EQ(chart->body.size(), std::filesystem::file_size("/usr/share/javascript/chart.js/chart.min.js"));
  }
  const auto config = body_of(s.client.Get("/api/config"));
  EXPECT_EQ(config["controls"], false);
  EXPECT_EQ(s.client.Get("/no/such/page")->status, 404);
}

TEST(WebServer, ServesTheTableAndARunsPointsAfterAStep) {
  Served s({});
  const auto table = body_of(s.client.Get("/api/runs"));
  ASSERT_EQ(table["runs"].size(), 1u);
  EXPECT_EQ(table["runs"][0]["id"], "r1");
  EXPECT_EQ(table["runs"][0]["step"], 10);
  EXPECT_EQ(table["runs"][0]["status"], "recording");
  const auto all = body_of(s.client.Get("/api/runs/r1"));
  EXPECT_EQ(all["k"].size(), 11u);
  EXPECT_EQ(all["xi"][1][3], 0.25);
  EXPECT_EQ(all["disturbances"], nlohmann::json::parse("[[4, 6]]"));
  const auto later = body_of(s.client.Get("/api/runs/r1?after=7"));
  EXPECT_EQ(later["k"], nlohmann::json::parse("[8, 9, 10]"));
}

TEST(WebServer, RefusesBadInput) {
  Served s({});
  EXPECT_EQ(s.client.Get("/api/runs/nope")->status, 404);
  EXPECT_EQ(s.client.Get("/api/stream?run=nope")->status, 404);
  EXPECT_EQ(s.client.Get("/api/runs/.hidden")->status, 400);
  EXPECT_EQ(s.client.Get("/api/runs/a%20b")->status, 400);
  EXPECT_EQ(s.client.Get("/api/runs/" + std::string(65, 'x'))->status, 400);
  for (const char* after : {"abc", "-2", "1.5", "99999999999999999999", "3x"}) {
    EXPECT_EQ(s.client.Get(std::string("/api/runs/r1?after=") + after)->status, 400) << after;
    EXPECT_EQ(s.client.Get(std::string("/api/stream?run=r1&after=") + after)->status, 400) << after;
  }
  const auto error = body_of(s.client.Get("/api/runs/r1?after=abc"));
  EXPECT_EQ(error["error"], "after: expected an integer >= -1");
  EXPECT_EQ(s.client.Get("/api/campaigns/nope")->status, 404);
  EXPECT_EQ(s.client.Get("/api/campaigns/..")->status, 400);
  // Oversized: a request line over 8 KiB, a body over the limit.
  EXPECT_EQ(s.client.Get("/api/runs/r1?after=" + std::string(10000, '1'))->status, 414);
  auto big = s.client.Post("/api/runs/r1/stop", std::string(100 * 1024, 'x'), "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
}

TEST(WebServer, ControlsAreOffByDefault) {
  Served s({});
  httplib::Headers token{{"X-PMA-Token", "anything"}};
  auto r = s.client.Post("/api/runs/r1/stop", token, "{}", "application/json");
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(body_of(r)["error"].get<std::string>().find("read-only"), std::string::npos);
}

TEST(WebServer, ControlsNeedTheTokenAndALiveRun) {
  std::vector<std::string> calls;
  WebControls controls;
  controls.disturb = [&](const std::string& run, const nlohmann::json& request) {
    if (!request.contains("profile")) throw ControlRejected("expected a profile");
    calls.push_back("disturb " + run + " " + request["profile"].get<std::string>());
    return std::string("accepted");
  };
  controls.gains = [&](const std::string& run, const nlohmann::json&) -> std::string {
    throw std::runtime_error("no controller of run '" + run + "' answered");
  };
  controls.stop = [&](const std::string& run) {
    calls.push_back("stop " + run);
    return std::string("STOP sent");
  };
  WebOptions options;
  options.controls = controls;
  options.token = "0123456789abcdef0123456789abcdef";
  Served s(options);
  const std::string body = R"({"profile": "step", "window": [1, 2], "amplitude": 3})";
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", body, "application/json")->status, 401);
  httplib::Headers wrong{{"X-PMA-Token", "0123456789abcdef0123456789abcdee"}};
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", wrong, body, "application/json")->status, 403);
  httplib::Headers shorter{{"X-PMA-Token", "0123"}};
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", shorter, body, "application/json")->status, 403);
  EXPECT_TRUE(calls.empty());
  httplib::Headers right{{"X-PMA-Token", options.token}};
  auto ok = s.client.Post("/api/runs/r1/disturb", right, body, "application/json");
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(body_of(ok)["result"], "accepted");
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", right, "{}", "application/json")->status, 400);
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", right, "[1, 2", "application/json")->status, 400);
  EXPECT_EQ(s.client.Post("/api/runs/r1/disturb", right, "[1, 2]", "application/json")->status, 400);
  EXPECT_EQ(s.client.Post("/api/runs/zz/disturb", right, body, "application/json")->status, 404);
  EXPECT_EQ(s.client.Post("/api/runs/r1/gains", right, "{}", "application/json")->status, 502);
  EXPECT_EQ(s.client.Post("/api/runs/r1/stop", right, "", "application/json")->status, 200);
  EXPECT_EQ(calls, (std::vector<std::string>{"disturb r1 step", "stop r1"}));
  EXPECT_THROW(WebServer(
                   [] {
                     WebOptions o;
                     o.controls = WebControls{};
                     return o;
                   }(),
                   nullptr),
               std::invalid_argument);
}

TEST(WebServer, StreamsTheTableAndTheRunsNewPoints) {
  auto live = one_live_run();
  Served s({}, live);
  std::string received;
  std::atomic<bool> added{false};
  auto r = s.client.Get("/api/stream?run=r1&after=8", [&](const char* data, std::size_t n) {
    received.append(data, n);
    if (!added && received.find("event: run") != std::string::npos) {
      added = true;
      live->add_row("r1", 11, std::vector<double>{0.1, 0.2}, std::vector<double>{0, 0}, {});
    }
    // Done at the second run event: the one with step 11 alone.
    return received.find("\"k\":[11]") == std::string::npos;
  });
  EXPECT_NE(received.find("event: table\ndata: {\"runs\":[{"), std::string::npos);
  EXPECT_NE(received.find("\"k\":[9,10]"), std::string::npos) << received;
  EXPECT_NE(received.find("\"k\":[11]"), std::string::npos) << received;
}

TEST(WebServer, OpensStoredRunsAndCampaigns) {
  TempDir dir;
  const auto run = dir.path() / "old";
  std::filesystem::create_directories(run);
  std::ofstream(run / "summary.json") << R"({"scenario": "s", "status": "ok", "steps": 2, "h": 0.5,
      "metrics": {"ise": 0.25}, "controller_faults": 1, "monitor": {"rows": 3, "rejected_samples": 2,
      "lost_peers": []}, "plant_summary": {"loop": {"late_commands": 4, "missing_commands": 5,
      "period_p50_us": 10.0, "period_p99_us": 20.0}}})";
  std::ofstream(run / "trajectory.csv") << "k,t,xi_0,ref_0,u_0,d_0\n0,0,1,0,0,0\n1,0.5,2,0,0,7\n2,1,3,0,0,0\n";
  const auto bad = dir.path() / "bad";
  std::filesystem::create_directories(bad);
  std::ofstream(bad / "summary.json") << R"({"status": "ok", "steps": 1, "h": 0.5, "monitor": {"rows": 2}})";
  std::ofstream(bad / "trajectory.csv") << "k,t,xi_0,ref_0,u_0,d_0\n0,0,1,0,0\n";
  {
    auto store = optimizer::CampaignStore::create(dir.path() / "t_campaign" / "campaign.sqlite",
                                                  {{"name", "t"}, {"studies", nlohmann::json::array()}});
    store.add_study("a", {{"id", "a"},
                          {"backend", "inproc"},
                          {"scenario", {{"name", "s"}}},
                          {"optimizer", {{"algorithm", "LN_SBPLX"}, {"seed", 1}, {"max_evaluations", 10}}}});
    std::int64_t id = 0;
    for (const double f : {3.0, 1.0, 2.0}) {
      optimizer::StoredEvaluation e;
      e.study = "a";
      e.id = id++;
      e.x = {0.5};
      e.f = f;
      e.worker = "w1";
      ASSERT_TRUE(store.record_evaluation(e));
    }
  }
  WebOptions options;
  options.out = dir.path();
  Served s(options);
  const auto table = body_of(s.client.Get("/api/runs"));
  ASSERT_EQ(table["runs"].size(), 3u);  // bad and old stored (by time), then the live r1
  const auto old = body_of(s.client.Get("/api/runs/old"));
  EXPECT_EQ(old["k"], nlohmann::json::parse("[0, 1, 2]"));
  EXPECT_EQ(old["xi"][0], nlohmann::json::parse("[1.0, 2.0, 3.0]"));
  EXPECT_EQ(old["disturbances"], nlohmann::json::parse("[[1, 1]]"));
  EXPECT_EQ(old["run"]["live"], false);
  EXPECT_EQ(old["run"]["faults"], 3);
  EXPECT_EQ(old["run"]["late_commands"], 4);
  EXPECT_EQ(old["run"]["period_p99_us"], 20.0);
  EXPECT_EQ(old["run"]["step"], 2);
  EXPECT_EQ(s.client.Get("/api/runs/bad")->status, 500);
  const auto campaigns = body_of(s.client.Get("/api/campaigns"));
  ASSERT_EQ(campaigns["campaigns"].size(), 1u);
  EXPECT_EQ(campaigns["campaigns"][0]["name"], "t_campaign");
  EXPECT_EQ(campaigns["campaigns"][0]["evaluations"], 3);
  const auto c = body_of(s.client.Get("/api/campaigns/t_campaign"));
  EXPECT_EQ(c["studies"][0]["algorithm"], "LN_SBPLX");
  EXPECT_EQ(c["studies"][0]["best"], nlohmann::json::parse("[[1, 3.0], [2, 1.0], [3, 1.0]]"));
  EXPECT_EQ(c["studies"][0]["best_f"], 1.0);
  ASSERT_EQ(c["workers"].size(), 1u);
  EXPECT_EQ(c["workers"][0]["name"], "w1");
  EXPECT_EQ(c["workers"][0]["evaluations"], 3);
  EXPECT_EQ(c["workers"][0]["state"], "busy");  // just stored, the study still pending
}

TEST(HttpAddress, ParsesPortAndAddress) {
  EXPECT_EQ(parse_http_address("8080").address, "127.0.0.1");
  EXPECT_EQ(parse_http_address("8080").port, 8080);
  EXPECT_EQ(parse_http_address("0.0.0.0:0").address, "0.0.0.0");
  for (const char* bad : {"", "x", "65536", "-1", "a b:80", ":80", "1.2.3.4:"}) {
    EXPECT_THROW((void)parse_http_address(bad), std::invalid_argument) << bad;
  }
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("localhost"));
  EXPECT_FALSE(is_loopback("0.0.0.0"));
  EXPECT_EQ(make_token().size(), 32u);
  EXPECT_NE(make_token(), make_token());
}

}  // namespace
}  // namespace pma::web
