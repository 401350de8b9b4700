#include "load/load_report.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <functional>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/context.hpp"
#include "common/planner_options.hpp"
#include "common/record_convert.hpp"
#include "rstar/core/cost_model.hpp"
#include "rstar/records/records.hpp"

namespace rstar::cli {
namespace {

using nlohmann::ordered_json;

constexpr const char* kKind = "load";

std::string number_text(double value) {
  std::ostringstream s;
  s << std::setprecision(17) << value;
  return s.str();
}

const std::string& attribute(const std::map<std::string, std::string>& a, const std::string& key) {
  const auto it = a.find(key);
  if (it == a.end()) throw InputError("the records' header has no '" + key + "' attribute");
  return it->second;
}

template <typename T>
T parse_number(const std::map<std::string, std::string>& a, const std::string& key) {
  const std::string& text = attribute(a, key);
  T value{};
  if constexpr (std::is_floating_point_v<T>) {
    std::istringstream s(text);
    s >> value;
    if (!s || !s.eof())
      throw InputError("header attribute " + key + " '" + text + "' is no number");
  } else {
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc{} || ptr != text.data() + text.size()) {
      throw InputError("header attribute " + key + " '" + text + "' is no whole number");
    }
  }
  return value;
}

std::optional<client::Status> parse_client_status(const std::string& text) {
  for (int i = 0; i <= static_cast<int>(client::Status::server_lost); ++i) {
    const auto s = static_cast<client::Status>(i);
    if (client::to_string(s) == text) return s;
  }
  return std::nullopt;
}

bool is_reply(client::Status s) {
  return s != client::Status::lost && s != client::Status::no_server &&
         s != client::Status::server_lost;
}

std::uint64_t non_negative(std::int64_t v) {
  return v < 0 ? 0 : static_cast<std::uint64_t>(v);
}

std::string percent(std::uint64_t part, std::uint64_t whole) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1)
    << (whole == 0 ? 0.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole)) << " %";
  return s.str();
}

std::string settings_line(const LoadSettings& s) {
  std::ostringstream out;
  if (s.mode == LoadMode::closed) {
    out << "closed loop, concurrency " << s.concurrency;
  } else {
    out << "open loop, Poisson arrivals at " << s.rate << "/s";
  }
  if (s.requests > 0) out << ", " << s.requests << " requests";
  if (s.duration_s > 0) out << (s.requests > 0 ? " or " : ", ") << s.duration_s << " s";
  if (s.warmup_s > 0) out << " after a " << s.warmup_s << " s warm-up";
  out << "; deadline " << s.reply_wait_ms << " ms per request";
  return out.str();
}

std::string lost_banner(const LoadSummary& summary, const LoadSettings& settings) {
  std::string text;
  if (summary.lost() > 0) {
    text += "!!! " + std::to_string(summary.lost()) + " of " + std::to_string(summary.requests()) +
            " requests LOST: sent, but no reply within the " +
            std::to_string(settings.reply_wait_ms) +
            " ms deadline; they are not in the latencies !!!\n";
  }
  if (summary.no_server() > 0) {
    text += "!!! " + std::to_string(summary.no_server()) +
            " requests NOT SENT: no server was matched before their deadline !!!\n";
  }
  if (summary.server_lost() > 0) {
    text += "!!! " + std::to_string(summary.server_lost()) +
            " requests FAILED: their server went away and no other live server could take them "
            "!!!\n";
  }
  return text;
}

ordered_json histogram_json(const Histogram& h) {
  ordered_json j;
  j["count"] = h.count();
  j["p50"] = h.percentile(0.5);
  j["p90"] = h.percentile(0.9);
  j["p99"] = h.percentile(0.99);
  j["p99_9"] = h.percentile(0.999);
  j["max"] = h.max();
  j["mean"] = h.mean();
  return j;
}

std::string mode_name(LoadMode m) {
  return m == LoadMode::closed ? "closed" : "open";
}

records::RunRecord to_record(const LoadSample& s) {
  records::RunRecord rec;
  records::RequestSummary& req = *rec.mutable_request();
  const core::Query& q = s.query;
  req.set_map_id(s.map_id);
  req.set_start_x(q.start.x);
  req.set_start_y(q.start.y);
  req.set_goal_x(q.goal.x);
  req.set_goal_y(q.goal.y);
  req.set_algorithm(std::string(core::to_string(q.algorithm)));
  if (q.algorithm == core::Algorithm::rstar)
    req.set_variant(std::string(core::to_string(q.variant)));
  req.set_k(q.rstar.k);
  req.set_delta(q.rstar.delta);
  req.set_m(q.rstar.m);
  req.set_weight(q.weight);
  req.set_seed(q.seed);
  req.set_costs(q.costs.name());
  req.set_diagonal_rule(std::string(to_string(q.diagonal)));
  req.set_timeout_us(s.planning_timeout_ms * 1000);

  rec.set_status(std::string(client::to_string(s.status)));
  rec.set_message(s.message);
  fill_telemetry(*rec.mutable_telemetry(), s.telemetry, q.costs);

  rec.set_queue_wait_us(s.queue_wait_us);
  rec.set_end_to_end_us(s.end_to_end_us());
  rec.set_server_id(s.server_id);
  records::LoadRequest& l = *rec.mutable_load();
  l.set_sequence(s.sequence);
  l.set_problem(s.problem);
  l.set_scheduled_us(s.scheduled_us);
  l.set_sent_us(s.sent_us);
  l.set_finished_us(s.finished_us);
  l.set_path_valid(s.path_valid);
  l.set_failovers(s.failovers);
  rec.set_finished_unix_us(std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count());
  return rec;
}

LoadSample from_record(const records::RunRecord& rec, std::size_t index) {
  const std::string where = "record " + std::to_string(index);
  if (!rec.has_load()) throw InputError(where + " is not a load tool's (no load fields)");
  LoadSample s;
  const records::RequestSummary& req = rec.request();
  core::Query& q = s.query;
  try {
    q.algorithm = core::parse_algorithm(req.algorithm());
    if (!req.variant().empty()) q.variant = core::parse_rstar_variant(req.variant());
    q.costs = core::CostModel::parse(req.costs());
  } catch (const std::invalid_argument& e) {
    throw InputError(where + ": " + e.what());
  }
  s.map_id = req.map_id();
  q.start = {req.start_x(), req.start_y()};
  q.goal = {req.goal_x(), req.goal_y()};
  q.rstar.k = req.k();
  q.rstar.delta = req.delta();
  q.rstar.m = req.m();
  q.weight = req.weight();
  q.seed = req.seed();
  q.diagonal = req.diagonal_rule() == "corner_cutting" ? core::DiagonalRule::corner_cutting
                                                       : core::DiagonalRule::no_corner_cutting;
  s.planning_timeout_ms = req.timeout_us() / 1000;

  const std::optional<client::Status> status = parse_client_status(rec.status());
  if (!status) throw InputError(where + ": unknown status '" + rec.status() + "'");
  s.status = *status;
  s.message = rec.message();
  s.server_id = rec.server_id();
  s.telemetry = read_telemetry(rec.telemetry(), q.costs);
  s.queue_wait_us = rec.queue_wait_us();
  const records::LoadRequest& l = rec.load();
  s.sequence = l.sequence();
  s.problem = l.problem();
  s.scheduled_us = l.scheduled_us();
  s.sent_us = l.sent_us();
  s.finished_us = l.finished_us();
  s.path_valid = l.path_valid();
  s.failovers = l.failovers();
  return s;
}

/// The fields of a sample that CSV and JSON Lines export, in order.
struct Field {
  const char* name;
  std::function<ordered_json(const LoadSample&)> value;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"sequence", [](const LoadSample& s) { return ordered_json(s.sequence); }},
      {"problem", [](const LoadSample& s) { return ordered_json(s.problem); }},
      {"map_id", [](const LoadSample& s) { return ordered_json(s.map_id); }},
      {"start_x", [](const LoadSample& s) { return ordered_json(s.query.start.x); }},
      {"start_y", [](const LoadSample& s) { return ordered_json(s.query.start.y); }},
      {"goal_x", [](const LoadSample& s) { return ordered_json(s.query.goal.x); }},
      {"goal_y", [](const LoadSample& s) { return ordered_json(s.query.goal.y); }},
      {"algorithm",
       [](const LoadSample& s) {
         return ordered_json(std::string(core::to_string(s.query.algorithm)));
       }},
      {"status",
       [](const LoadSample& s) { return ordered_json(std::string(client::to_string(s.status))); }},
      {"server_id", [](const LoadSample& s) { return ordered_json(s.server_id); }},
      {"scheduled_us", [](const LoadSample& s) { return ordered_json(s.scheduled_us); }},
      {"sent_us", [](const LoadSample& s) { return ordered_json(s.sent_us); }},
      {"finished_us", [](const LoadSample& s) { return ordered_json(s.finished_us); }},
      {"end_to_end_us", [](const LoadSample& s) { return ordered_json(s.end_to_end_us()); }},
      {"queue_wait_us", [](const LoadSample& s) { return ordered_json(s.queue_wait_us); }},
      {"planning_us", [](const LoadSample& s) { return ordered_json(s.telemetry.time_us); }},
      {"cells", [](const LoadSample& s) { return ordered_json(s.telemetry.cells); }},
      {"expansions", [](const LoadSample& s) { return ordered_json(s.telemetry.expansions); }},
      {"cost", [](const LoadSample& s) { return ordered_json(s.telemetry.cost); }},
      {"length", [](const LoadSample& s) { return ordered_json(s.telemetry.length); }},
      {"path_valid", [](const LoadSample& s) { return ordered_json(s.path_valid); }},
      {"failovers", [](const LoadSample& s) { return ordered_json(s.failovers); }},
      {"message", [](const LoadSample& s) { return ordered_json(s.message); }},
  };
  return f;
}

std::string csv_cell(const ordered_json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (!v.is_string()) return v.dump();
  const std::string text = v.get<std::string>();
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

// ---- Settings ----------------------------------------------------------------------------------

std::map<std::string, std::string> LoadSettings::to_attributes() const {
  return {{"load.mode", mode_name(mode)},
          {"load.concurrency", std::to_string(concurrency)},
          {"load.rate", number_text(rate)},
          {"load.duration_s", number_text(duration_s)},
          {"load.requests", std::to_string(requests)},
          {"load.warmup_s", number_text(warmup_s)},
          {"load.reply_wait_ms", std::to_string(reply_wait_ms)},
          {"load.workload", workload},
          {"load.map_ref", map_ref ? "true" : "false"},
          {"load.planner", planner}};
}

LoadSettings LoadSettings::from_attributes(const std::map<std::string, std::string>& a) {
  LoadSettings s;
  const std::string& mode = attribute(a, "load.mode");
  if (mode != "closed" && mode != "open") throw InputError("unknown load mode '" + mode + "'");
  s.mode = mode == "closed" ? LoadMode::closed : LoadMode::open;
  s.concurrency = parse_number<std::uint64_t>(a, "load.concurrency");
  s.rate = parse_number<double>(a, "load.rate");
  s.duration_s = parse_number<double>(a, "load.duration_s");
  s.requests = parse_number<std::uint64_t>(a, "load.requests");
  s.warmup_s = parse_number<double>(a, "load.warmup_s");
  s.reply_wait_ms = parse_number<std::uint64_t>(a, "load.reply_wait_ms");
  s.workload = attribute(a, "load.workload");
  s.map_ref = attribute(a, "load.map_ref") == "true";
  s.planner = attribute(a, "load.planner");
  return s;
}

// ---- Summary -----------------------------------------------------------------------------------

void LoadSummary::add(const LoadSample& s) {
  ++requests_;
  ++statuses_[std::string(client::to_string(s.status))];
  if (s.status != client::Status::ok && s.status != client::Status::no_path) ++errors_;
  if (s.status == client::Status::ok && !s.path_valid) ++invalid_paths_;
  if (s.status == client::Status::lost) ++lost_;
  if (s.status == client::Status::no_server) ++no_server_;
  if (s.status == client::Status::server_lost) ++server_lost_;
  if (!is_reply(s.status)) return;
  ++replies_;
  ++(s.failovers == 0 ? first_server_ : after_failover_);
  ++servers_[s.server_id];
  const std::int64_t since_sent = s.finished_us - s.sent_us;
  end_to_end_.record(non_negative(s.end_to_end_us()));
  planning_.record(non_negative(s.telemetry.time_us));
  queue_wait_.record(non_negative(s.queue_wait_us));
  transport_.record(non_negative(since_sent - s.queue_wait_us - s.telemetry.time_us));
  send_lag_.record(non_negative(s.sent_us - s.scheduled_us));
  last_reply_us_ = std::max(last_reply_us_, s.finished_us);
}

double LoadSummary::throughput() const {
  if (replies_ == 0 || last_reply_us_ <= 0) return 0;
  return static_cast<double>(replies_) * 1e6 / static_cast<double>(last_reply_us_);
}

void write_summary_text(std::ostream& out, const LoadSettings& settings,
                        const LoadSummary& summary) {
  const std::string banner = lost_banner(summary, settings);
  out << banner;
  out << "load: " << settings_line(settings) << '\n';
  out << "workload: " << settings.workload << ", "
      << (settings.map_ref ? "maps by reference" : "grids inline") << "; " << settings.planner
      << '\n';
  out << "requests: " << summary.requests() << " measured, " << summary.replies() << " replies, "
      << summary.lost() << " lost, " << summary.no_server() << " not sent\n";
  out << "servers' answers: " << summary.first_server() << " by the first server, "
      << summary.after_failover() << " after failover, " << summary.lost()
      << " failed by deadline, " << summary.server_lost() << " failed by server loss\n";
  {
    std::ostringstream t;
    t << std::fixed << std::setprecision(1) << summary.throughput() << " replies/s ("
      << summary.replies() << " replies in " << std::setprecision(3)
      << static_cast<double>(summary.last_reply_us()) / 1e6 << " s)";
    out << "throughput: " << t.str() << '\n';
  }
  out << "latency of the " << summary.replies() << " replies, µs:\n";
  out << "  " << std::left << std::setw(20) << "" << std::right;
  for (const char* h : {"p50", "p90", "p99", "p99.9", "max", "mean"})
    out << std::setw(10) << h;
  out << '\n';
  auto row = [&](const char* name, const Histogram& h) {
    out << "  " << std::left << std::setw(20) << name << std::right;
    for (const double q : {0.5, 0.9, 0.99, 0.999})
      out << std::setw(10) << h.percentile(q);
    out << std::setw(10) << h.max();
    std::ostringstream mean;
    mean << std::fixed << std::setprecision(1) << h.mean();
    out << std::setw(10) << mean.str() << '\n';
  };
  row(settings.mode == LoadMode::open ? "end to end (sched.)" : "end to end", summary.end_to_end());
  row("planning", summary.planning());
  row("queue wait", summary.queue_wait());
  row("transport + other", summary.transport());
  if (settings.mode == LoadMode::open) row("send lag", summary.send_lag());
  out << "statuses:";
  for (const auto& [status, count] : summary.statuses())
    out << ' ' << status << ' ' << count << " (" << percent(count, summary.requests()) << ")";
  out << '\n';
  out << "servers:";
  if (summary.servers().empty()) out << " none answered";
  for (const auto& [server, count] : summary.servers())
    out << ' ' << (server.empty() ? "(no id)" : server) << ' ' << count << " ("
        << percent(count, summary.replies()) << ")";
  out << '\n';
  if (summary.invalid_paths() > 0) {
    out << "!!! " << summary.invalid_paths()
        << " INVALID paths (ok, but core::check_path failed)\n";
  }
  out << banner;
}

void write_summary_json(std::ostream& out, const LoadSettings& settings,
                        const LoadSummary& summary) {
  ordered_json j;
  ordered_json& s = j["settings"];
  s["mode"] = mode_name(settings.mode);
  s["concurrency"] = settings.concurrency;
  s["rate"] = settings.rate;
  s["duration_s"] = settings.duration_s;
  s["requests"] = settings.requests;
  s["warmup_s"] = settings.warmup_s;
  s["reply_wait_ms"] = settings.reply_wait_ms;
  s["workload"] = settings.workload;
  s["map_ref"] = settings.map_ref;
  s["planner"] = settings.planner;
  j["requests"] = summary.requests();
  j["replies"] = summary.replies();
  j["lost"] = summary.lost();
  j["not_sent"] = summary.no_server();
  j["first_server"] = summary.first_server();
  j["after_failover"] = summary.after_failover();
  j["failed_by_deadline"] = summary.lost();
  j["failed_server_lost"] = summary.server_lost();
  j["invalid_paths"] = summary.invalid_paths();
  j["errors"] = summary.errors();
  j["throughput_per_s"] = summary.throughput();
  j["last_reply_s"] = static_cast<double>(summary.last_reply_us()) / 1e6;
  ordered_json& l = j["latency_us"];
  l["end_to_end"] = histogram_json(summary.end_to_end());
  l["planning"] = histogram_json(summary.planning());
  l["queue_wait"] = histogram_json(summary.queue_wait());
  l["transport"] = histogram_json(summary.transport());
  l["send_lag"] = histogram_json(summary.send_lag());
  j["statuses"] = summary.statuses();
  j["servers"] = summary.servers();
  const std::string banner = lost_banner(summary, settings);
  if (!banner.empty()) j["warning"] = banner.substr(0, banner.size() - 1);
  out << j.dump(2) << '\n';
}

LoadVerdict verdict(const LoadSummary& summary, const LoadSettings& settings) {
  const auto count = [&](const char* status) {
    const auto it = summary.statuses().find(status);
    return it == summary.statuses().end() ? std::uint64_t{0} : it->second;
  };
  if (summary.lost() > 0 || summary.no_server() > 0 || summary.server_lost() > 0) {
    std::string reason;
    if (summary.server_lost() > 0) {
      reason = std::to_string(summary.server_lost()) +
               " requests failed: their server went away and no other could take them";
    }
    if (summary.lost() > 0) {
      reason += (reason.empty() ? "" : ", ") + std::to_string(summary.lost()) +
                " requests lost (no reply within " + std::to_string(settings.reply_wait_ms) +
                " ms)";
    }
    if (summary.no_server() > 0) {
      reason += (reason.empty() ? "" : ", ") + std::to_string(summary.no_server()) +
                " requests not sent (no server)";
    }
    return {kExitUnavailable, reason};
  }
  if (count("internal") > 0 || summary.invalid_paths() > 0) {
    return {kExitInternal, std::to_string(count("internal")) + " internal errors, " +
                               std::to_string(summary.invalid_paths()) + " invalid paths"};
  }
  std::uint64_t refused = 0;
  for (const char* s : {"busy", "shutting_down", "unknown_map", "grid_too_large", "malformed"})
    refused += count(s);
  if (refused > 0) {
    return {kExitRejected, std::to_string(refused) +
                               " requests refused by the server (busy, shutting_down, unknown_map, "
                               "grid_too_large or malformed)"};
  }
  const std::uint64_t not_ok = summary.requests() - count("ok");
  if (not_ok > 0) {
    return {kExitNotOk, std::to_string(not_ok) + " requests planned with an outcome other than ok"};
  }
  return {kExitOk, ""};
}

// ---- Records -----------------------------------------------------------------------------------

struct LoadRecordWriter::Impl {
  std::optional<records::RecordWriter> writer;
};

LoadRecordWriter::LoadRecordWriter(const std::filesystem::path& file, const LoadSettings& settings,
                                   const std::string& tool_version, const std::string& description)
    : impl_(std::make_unique<Impl>()) {
  records::FileHeader header = records::make_header(kKind, tool_version, description);
  for (const auto& [key, value] : settings.to_attributes())
    (*header.mutable_attributes())[key] = value;
  try {
    impl_->writer.emplace(records::RecordWriter::create(file, header));
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

LoadRecordWriter::~LoadRecordWriter() = default;

void LoadRecordWriter::write(const LoadSample& sample) {
  impl_->writer->write(to_record(sample));
}

LoadRecords read_load_records(const std::filesystem::path& file) {
  records::ReadResult read;
  try {
    read = records::read_records(file);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  if (read.header.kind() != kKind) {
    throw InputError("records file " + file.string() + " holds '" + read.header.kind() +
                     "' records, not a load run's");
  }
  LoadRecords r;
  const std::map<std::string, std::string> attributes(read.header.attributes().begin(),
                                                      read.header.attributes().end());
  r.settings = LoadSettings::from_attributes(attributes);
  r.description = read.header.description();
  r.tool_version = read.header.tool_version();
  r.problem = read.problem;
  r.samples.reserve(read.records.size());
  for (std::size_t i = 0; i < read.records.size(); ++i)
    r.samples.push_back(from_record(read.records[i], i));
  return r;
}

void write_samples_csv(std::ostream& out, const std::vector<LoadSample>& samples) {
  const std::vector<Field>& f = fields();
  for (std::size_t i = 0; i < f.size(); ++i)
    out << (i == 0 ? "" : ",") << f[i].name;
  out << '\n';
  for (const LoadSample& s : samples) {
    for (std::size_t i = 0; i < f.size(); ++i)
      out << (i == 0 ? "" : ",") << csv_cell(f[i].value(s));
    out << '\n';
  }
}

void write_samples_jsonl(std::ostream& out, const std::vector<LoadSample>& samples) {
  for (const LoadSample& s : samples) {
    ordered_json j;
    for (const Field& f : fields())
      j[f.name] = f.value(s);
    out << j.dump() << '\n';
  }
}

}  // namespace rstar::cli
