#include "cli/run_cli.hpp"

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <memory>
#include <vector>

#include "cli/commands.hpp"
#include "cli/experiment_command.hpp"
#include "cli/load_command.hpp"
#include "rstar/core/map_io.hpp"

namespace rstar::cli {
namespace {

constexpr const char* kExitCodesText =
    "Exit codes: 0 ok, 1 planning outcome not ok, 2 bad command line or input file,\n"
    "3 no server (or no reply) in time, 4 internal error, 5 the server refused the request.";

}  // namespace

int run_cli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(err, /*force_flush=*/true);
  spdlog::logger log("rstar-client", sink);
  log.set_pattern("rstar-client [%l] %v");
  log.set_level(spdlog::level::warn);

  try {
    CLI::App app("rstar-client: grid path planning with R*, A* and weighted A*", "rstar-client");
    app.require_subcommand(1);
    app.failure_message([](const CLI::App* failed, const CLI::Error& e) {
      std::string help = "rstar-client";
      for (const CLI::App* sub : failed->get_subcommands())
        help += " " + sub->get_name();
      return "error: " + std::string(e.what()) + "\nRun '" + help +
             " --help' for more information.\n";
    });
    app.fallthrough();  // --log-level is accepted after the command name too
    std::string log_level = "warn";
    app.add_option("--log-level", log_level,
                   "Diagnostics on stderr: trace, debug, info, warn, "
                   "error, critical or off")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
        ->capture_default_str();
    app.footer(
        std::string("Run 'rstar-client COMMAND --help' for a command's options.\n\n"
                    "Examples:\n"
                    "  rstar-client plan --local --map m.map --start 1,1 --goal 40,30\n"
                    "  rstar-client plan --domain 7 --map m.map --start 1,1 --goal 40,30\n"
                    "  rstar-client status --domain 7\n"
                    "  rstar-client scen --local --map m.map --scen m.map.scen --limit 10\n"
                    "  rstar-client generate --type tetris --seed 3 --out tetris_3.map\n"
                    "  rstar-client load --domain 7 --testbed rect --concurrency 8 --duration 30\n"
                    "  rstar-client report run.pb\n\n") +
        kExitCodesText);

    PlanCommand plan;
    ScenCommand scen;
    GenerateCommand generate;
    CLI::App* plan_app = add_plan_command(app, plan);
    CLI::App* scen_app = add_scen_command(app, scen);
    CLI::App* generate_app = add_generate_command(app, generate);
    StatusCommand status;
    CLI::App* status_app = add_status_command(app, status);
    ExperimentCommand experiment;
    CLI::App* experiment_app = add_experiment_command(app, experiment);
    LoadCommand load;
    CLI::App* load_app = add_load_command(app, load);
    ReportCommand report;
    CLI::App* report_app = add_report_command(app, report);

    try {
      // CLI11 takes the arguments in reverse order.
      std::vector<std::string> reversed(args.rbegin(), args.rend());
      app.parse(reversed);
    } catch (const CLI::ParseError& e) {
      const int code = app.exit(e, out, err);
      return code == 0 ? kExitOk : kExitUsage;
    }
    log.set_level(spdlog::level::from_str(log_level));

    Context context{out, err, log};
    if (plan_app->parsed()) return run_plan(plan, context);
    if (scen_app->parsed()) return run_scen(scen, context);
    if (generate_app->parsed()) return run_generate(generate, context);
    if (status_app->parsed()) return run_status(status, context);
    if (experiment_app->parsed()) return run_experiment(experiment, context);
    if (load_app->parsed()) return run_load_command(load, context);
    if (report_app->parsed()) return run_report(report, context);
    err << "error: no command given\n";
    return kExitUsage;
  } catch (const InputError& e) {
    err << "error: " << e.what() << '\n';
    return kExitUsage;
  } catch (const core::MapFormatError& e) {
    err << "error: " << e.what() << '\n';
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "internal error: " << e.what() << '\n';
    return kExitInternal;
  } catch (...) {
    err << "internal error: unknown exception\n";
    return kExitInternal;
  }
}

}  // namespace rstar::cli
