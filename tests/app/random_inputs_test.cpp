// Replays a fixed corpus of random command lines (tests/app/data/random_inputs.txt, made by
// scripts/make-random-inputs.py with a fixed seed): sensible values, boundaries, NaN and inf,
// non-numbers, unknown names. None may crash or hang; each ends with exit 0 or with a documented
// failure status and a message that names the parameter or option at fault.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>

#include "tests/app/cli_support.hpp"

namespace flexframe {
namespace {

std::vector<std::string> corpus() {
  std::vector<std::string> lines;
  std::ifstream in(FLEXFRAME_RANDOM_INPUTS);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  return lines;
}

/// Whether `message` names a model parameter ("Pendulum.L": a capitalised model name, a dot, a
/// name), a command-line option ("--rtol"), a solver option ("solver.rtol", "static.time") or a
/// misplaced subcommand.
bool names_a_parameter(const std::string& message) {
  for (const char* s : {"solver.", "static.", "not a subcommand"})
    if (message.find(s) != std::string::npos) return true;
  auto alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  for (std::size_t i = 0; i + 2 < message.size(); ++i) {
    if (message[i] == '-' && message[i + 1] == '-' && std::islower(message[i + 2])) return true;
    if (message[i] != '.' || !alpha(message[i + 1])) continue;
    std::size_t b = i;  // the word before the dot: a model name starts with a capital
    while (b > 0 && alpha(message[b - 1])) --b;
    if (b < i && std::isupper(static_cast<unsigned char>(message[b]))) return true;
  }
  return false;
}

class RandomInput : public ::testing::TestWithParam<std::string> {};

TEST(RandomInputCorpus, HasAtLeast200Lines) {
  EXPECT_GE(corpus().size(), 200u) << FLEXFRAME_RANDOM_INPUTS;
}

TEST_P(RandomInput, EndsCleanlyOrNamesWhatIsWrong) {
  std::string args = GetParam();
  if (args.rfind("run ", 0) == 0) args += " --out " + test::scratch(".csv");
  const auto start = std::chrono::steady_clock::now();
  // every valid line is short (small --t-end, --max-steps <= 3000): 120 s means it hangs
  const test::CliOutput o = test::run_cli(args, 120);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  SCOPED_TRACE("flexframe " + args + "\n" + o.err);
  ASSERT_NE(o.status, 124) << "hung: still running after " << seconds << " s";
  ASSERT_LT(o.status, 128) << "ended by signal " << o.status - 128;
  // 0 done, 2 bad input, 3 solver failure, 4 write failure (docs/errors.md); 1 is an internal
  // error, which bad input must never cause
  ASSERT_THAT(o.status, ::testing::AnyOf(0, 2, 3));
  if (o.status == 0) return;
  // the message names a model parameter (Model.name), a solver option (--rtol, solver.rtol,
  // static.time) or an unknown name it was given
  EXPECT_TRUE(names_a_parameter(o.err)) << "the message names no parameter or option";
}

INSTANTIATE_TEST_SUITE_P(Corpus, RandomInput, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return "line" + std::to_string(info.index + 1);
                         });

}  // namespace
}  // namespace flexframe
