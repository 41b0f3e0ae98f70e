// silo report: the self-contained HTML report of one hopper run folder (reports/ library).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common_options.hpp"
#include "silo/reports/run_report.hpp"
#include "silo/reports/study_report.hpp"

namespace silo::cli {
namespace {

struct ReportOptions {
  std::string run_dir;
  std::string out;  // default run_dir/report.html
};

void Run(const ReportOptions& o) {
  const std::string out = o.out.empty() ? o.run_dir + "/report.html" : o.out;
  if (std::filesystem::exists(o.run_dir + "/study.json"))
    reports::WriteStudyReport(o.run_dir, out);
  else
    reports::WriteRunReport(o.run_dir, out);
  std::cout << out << "\n";
}

}  // namespace

void RegisterReportCommand(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML report (inline SVG plots drawn by gnuplot, no network "
      "access,\n"
      "readable on a phone and printable) for a `silo dem run` output folder: summary table, "
      "outlet\n"
      "velocity with the TOMAS curve fitted to it and the one predicted without fitting, "
      "residuals,\n"
      "fitted t76 and b_min, mass flow, radial velocity profile, r-z maps of porosity and speed, "
      "and\n"
      "the run metadata. Every number comes from the folder's files, and the report names them;\n"
      "what is missing (e.g. no fit for an arched run) is said in words. Prints the report's "
      "path.\nFor a `silo study` folder (with study.json): the study report (all cases side by "
      "side, "
      "Table 2,\nforce-displacement curves) and a run report in each case's run folder.");
  cmd->add_option("DIR", o->run_dir,
                  "run folder written by silo dem run --out DIR (with summary.json, "
                  "timeseries.csv, radial_profile.csv, fields_t*.csv)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out,
                  "HTML file to write (default DIR/report.html); written atomically");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
