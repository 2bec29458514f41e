# validation/: the safety validation of a run.
#
# safecell_validation_report: `safecell report RUN_DIR`, the run's safety
# report (report.html) from the files a run wrote; reads files only (no
# simulation), runs gnuplot (gnuplot-nox) as a subprocess for the figures.
# summary.json's keys (summary_keys.h, a header only) are the runner's too.
safecell_module(safecell_validation_report
  SOURCES
    gnuplot.cc
    html.cc
    report.cc
    report_figures.cc
    report_measured.cc
    report_page.cc
    report_story.cc
    report_plot.cc
    report_topview.cc
    csv_table.cc
    json_fields.cc
    run_reader.cc
    summary_reader.cc
  PUBLIC_DEPS safecell_validation
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# safecell_validation: the figures the run's validation stage and the
# report share: the ISO/TS 15066 separation distance (ssm), the verdict,
# the scenario's content hash (sha256, OpenSSL's libcrypto), the
# watchers' error in their own uncertainty (error_calibration: a calibrated Z_d),
# the run's statistics fed by the tick (run_statistics: phases, the method's
# invariant, the perception error against the truth, the task's completion).
safecell_module(safecell_validation
  SOURCES
    error_calibration.cc
    estimate_consistency.cc
    run_statistics.cc
    sha256.cc
    ssm.cc
    verdict.cc
  PUBLIC_DEPS safecell_control Eigen3::Eigen
  PRIVATE_DEPS OpenSSL::Crypto nlohmann_json::nlohmann_json)
