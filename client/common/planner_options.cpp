#include "common/planner_options.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <stdexcept>
#include <string_view>

#include "rstar/core/cost_model.hpp"

namespace rstar::cli {
namespace {

constexpr std::int64_t kMaxTimeoutMs = 24LL * 3600 * 1000;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

}  // namespace

void add_planner_options(CLI::App& app, PlannerOptions& options) {
  const std::string group = "Planner";
  app.add_option("--algorithm,-a", options.algorithm,
                 "Search: rstar (R*), astar (A*) or wastar (weighted A*)")
      ->check(CLI::IsMember({"rstar", "astar", "wastar"}))
      ->capture_default_str()
      ->group(group);
  app.add_option("--variant", options.variant,
                 "R* variant: tail_safe (edge AVOID + lattice) or paper (as published)")
      ->check(CLI::IsMember({"tail_safe", "paper"}))
      ->capture_default_str()
      ->group(group);
  app.add_option(
         "--params", options.params,
         "R*: the bindings that set K, delta, m and weight when they are 0: paper "
         "(delta = dist/10, K = max(10, delta/20), m = delta/5, w = 3) or tuned (delta = "
         "dist/10, K = max(10, delta/40), m = delta/7, w = 5: fewer expansions, longer "
         "paths; fitted by `experiment --series fit`, see tests/experiment/results/README.md)")
      ->check(CLI::IsMember({"paper", "tuned"}))
      ->capture_default_str()
      ->group(group);
  app.add_option("--K,--k", options.k,
                 "R*: successors per expansion; 0 = binding K = max(10, delta/20)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(group);
  app.add_option("--delta", options.delta,
                 "R*: successor distance in cost units (cells with octile costs); 0 = binding "
                 "dist(start,goal)/10")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(group);
  app.add_option("--m", options.m, "R*: expansion limit of a local search; 0 = binding delta/5")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(group);
  app.add_option(
         "--weight,-w", options.weight,
         "Heuristic weight for wastar and rstar, >= 1; 0 = default (1 for astar, 3 otherwise)")
      ->check([](const std::string& text) -> std::string {
        double w = 0;
        if (!CLI::detail::lexical_cast(text, w)) return "weight '" + text + "' is not a number";
        if (w != 0 && !(w >= 1)) return "weight " + text + " must be 0 (default) or >= 1";
        return {};
      })
      ->capture_default_str()
      ->group(group);
  app.add_option("--seed,-s", options.seed, "Random seed (R*'s successor sampling)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(group);
  app.add_option("--costs", options.costs,
                 "Move costs: STRAIGHT,DIAGONAL (the paper's 10,14) or octile (1, sqrt 2)")
      ->check([](const std::string& text) -> std::string {
        try {
          (void)core::CostModel::parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      })
      ->type_name("S,D|octile")
      ->capture_default_str()
      ->group(group);
  app.add_flag("--corner-cutting", options.corner_cutting,
               "Allow a diagonal step past one blocked corner (default: both orthogonal "
               "neighbours must be free, the Moving AI rule)")
      ->group(group);
  app.add_option("--timeout-ms", options.timeout_ms,
                 "Give up (status timeout) after this many milliseconds; 0 = no limit")
      ->check(CLI::Range(std::int64_t{0}, kMaxTimeoutMs, "0.." + std::to_string(kMaxTimeoutMs)))
      ->capture_default_str()
      ->group(group);
  app.add_option("--max-expansions", options.max_expansions,
                 "Give up (status timeout) after this many expansions, local searches included; "
                 "0 = no limit")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->group(group);
}

core::Query make_query(const PlannerOptions& options, core::Cell start, core::Cell goal) {
  core::Query query;
  query.start = start;
  query.goal = goal;
  query.algorithm = core::parse_algorithm(options.algorithm);
  query.variant = core::parse_rstar_variant(options.variant);
  query.costs = core::CostModel::parse(options.costs);
  query.diagonal = options.corner_cutting ? core::DiagonalRule::corner_cutting
                                          : core::DiagonalRule::no_corner_cutting;
  query.weight = options.weight;
  query.rstar.k = options.k;
  query.rstar.delta = options.delta;
  query.rstar.m = options.m;
  query.seed = options.seed;
  const core::RStarBindings bindings = core::parse_bindings(options.params);
  if (query.algorithm == core::Algorithm::rstar && options.params != "paper") {
    const core::BoundRequest bound = core::bind_rstar_params(
        query.rstar, query.weight, query.costs.dist(start, goal), query.costs, bindings);
    query.rstar = bound.params;
    query.weight = bound.weight;
  }
  return query;
}

core::Budget make_budget(const PlannerOptions& options, std::stop_token stop) {
  core::Budget budget;
  if (options.timeout_ms > 0) {
    budget.deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(options.timeout_ms);
  }
  if (options.max_expansions > 0) budget.max_expansions = options.max_expansions;
  budget.stop = std::move(stop);
  return budget;
}

core::Cell parse_cell(const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos) {
    throw std::invalid_argument("'" + text + "' is not a cell: expected X,Y");
  }
  auto number = [&](std::string_view part, const char* axis) {
    part = trim(part);
    std::int32_t value = 0;
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc{} || ptr != part.data() + part.size()) {
      throw std::invalid_argument("'" + text + "' is not a cell: " + axis + " '" +
                                  std::string(part) + "' is not a whole number (expected X,Y)");
    }
    return value;
  };
  const std::string_view all(text);
  return {number(all.substr(0, comma), "x"), number(all.substr(comma + 1), "y")};
}

std::string_view to_string(core::DiagonalRule rule) {
  return rule == core::DiagonalRule::corner_cutting ? "corner_cutting" : "no_corner_cutting";
}

}  // namespace rstar::cli
