// Catch2's main for every test executable, with one default changed: a test case that checks
// nothing fails (NoAssertions), so no ctest entry can pass without asserting. ctest adds
// --warn NoTests (tests/CMakeLists.txt): an entry whose name matches no test case fails too.
// (Catch2 v2 takes one --warn on the command line, hence this one here.)
// The gisim runs the tests start draw no plots (GISIM_PLOTS=off: each would start Python and
// matplotlib, about a second) unless the environment says otherwise; the tests of the plots and
// of report.html turn them on for their own runs.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>

int main(int argc, char* argv[]) {
  setenv("GISIM_PLOTS", "off", 0);
  Catch::Session session;
  session.configData().warnings = Catch::WarnAbout::NoAssertions;
  if (const int status = session.applyCommandLine(argc, argv)) return status;
  return session.run();
}
