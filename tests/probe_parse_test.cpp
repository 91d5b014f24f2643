// [[probe]] tables: valid ones are typed as written, mistakes are errors that
// name the file, line, key, the bad value and what would be valid.
#include "scenario_text.hpp"

namespace demix {
namespace {

std::string with_probe(const std::string& probe) {
  Doc d;
  d.species +=
      "\n[[species]]\n"
      "name = \"sand\"\n"
      "density = 2600.0\n"
      "youngs_modulus = 1e7\n"
      "poisson_ratio = 0.25\n";
  d.stages += "\n" + probe;
  return d.str();
}

TEST(ProbeParse, ValidTablesAreTyped) {
  const Scenario sc = parse_scenario(with_probe("[[probe]]\n"
                                                "name = \"seg\"\n"
                                                "measure = \"vertical_radial\"\n"
                                                "species = [\"sand\", \"glass\"]\n"
                                                "every = 0.05\n"
                                                "stages = [\"settle\"]\n"
                                                "[[probe]]\n"
                                                "name = \"sectors\"\n"
                                                "measure = \"mixing\"\n"
                                                "species = [\"glass\"]\n"
                                                "grid = \"circumferential\"\n"
                                                "bin_sizes = [30, 90]\n"
                                                "every = 0.1\n"),
                                     kFile);
  ASSERT_EQ(sc.probes.size(), 2u);
  EXPECT_EQ(sc.probes[0].measure, Measure::VerticalRadial);
  EXPECT_EQ(sc.probes[0].species, (std::vector<int>{1, 0}));
  EXPECT_EQ(sc.probes[0].stages, std::vector<std::string>{"settle"});
  EXPECT_EQ(sc.probes[1].bin_shape, BinShape::Circumferential);
  EXPECT_NEAR(sc.probes[1].bin_sizes[0], kPi / 6, 1e-15);  // degrees in the file
}

TEST(ProbeParse, MistakesNameKeyValueAndWhatIsValid) {
  const std::string head = "[[probe]]\nname = \"p\"\n";
  {
    const std::string t = with_probe(head + "measure = \"lacey\"\nevery = 0.1\n");
    EXPECT_INPUT_ERROR(t, "probe[0].measure", value_loc(t, "measure = "), "vertical_radial");
  }
  {
    const std::string t = with_probe(head + "measure = \"vertical_radial\"\nspecies = [\"sand\"]\nevery = 0.1\n");
    EXPECT_INPUT_ERROR(t, "probe[0].species", value_loc(t, "species = "), "give 2 species");
  }
  {
    const std::string t =
        with_probe(head + "measure = \"vertical_radial\"\nspecies = [\"sand\", \"gold\"]\nevery = 0.1\n");
    EXPECT_INPUT_ERROR(t, "probe[0].species", value_loc(t, "species = "), "no species named \"gold\"");
  }
  {
    const std::string t = with_probe(head + "measure = \"contacts\"\nevery = -1.0\n");
    EXPECT_INPUT_ERROR(t, "probe[0].every", value_loc(t, "every = "), "-1");
  }
  {
    const std::string t = with_probe(head + "measure = \"contacts\"\nevery = 0.1\nstages = [\"shake\"]\n");
    EXPECT_INPUT_ERROR(t, "probe[0].stages", value_loc(t, "stages = "), "no stage named \"shake\"");
  }
  {
    // A key of another measure is a mistake, not silently ignored.
    const std::string t = with_probe(head + "measure = \"contacts\"\nevery = 0.1\nbin_sizes = [0.01]\n");
    EXPECT_INPUT_ERROR(t, "probe[0].bin_sizes", value_loc(t, "bin_sizes = "), "valid keys here are: every, measure, name");
  }
  {
    const std::string t = with_probe(head +
                                     "measure = \"local_grid\"\nspecies = [\"sand\"]\nevery = 0.1\n"
                                     "origin = [0.0, 0.0, 0.0]\nwidth = 0.1\nheight = 0.1\n"
                                     "thresholds = [0.5, 1.2, 1.1, 1.5]\n");
    EXPECT_INPUT_ERROR(t, "probe[0].thresholds", value_loc(t, "thresholds = "), "four increasing");
  }
  {
    const std::string t = with_probe("[[probe]]\nname = \"a/b\"\nmeasure = \"contacts\"\nevery = 0.1\n");
    EXPECT_INPUT_ERROR(t, "probe[0].name", find_loc(t, "\"a/b\""), "file name");
  }
  {
    const std::string t = with_probe(head + "measure = \"contacts\"\nevery = 0.1\n" + head +
                                     "measure = \"contacts\"\nevery = 0.2\n");
    EXPECT_INPUT_ERROR(t, "probe[1].name", find_loc(t, "\"p\"", 0, 1), "given twice");
  }
}

}  // namespace
}  // namespace demix
