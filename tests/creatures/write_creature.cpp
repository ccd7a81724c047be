// write_creature SEED OUT.obj [--triangles N] [--plain] [--turn DEGREES]: writes a procedural creature
// (creature.h) for looking at and for trying the editor and the CLI on: with its parts as OBJ groups,
// or plain; turned about the axis (0.3, 1, 0.2) as the tests turn it.
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

#include "core/base/error.h"
#include "tests/creatures/creature.h"

int main(int argc, char** argv) {
  CLI::App cli{"Write a procedural creature as OBJ"};
  unsigned seed = 1;
  std::string out;
  int triangles = 6000;
  bool plain = false;
  double turn = 0;
  cli.add_option("seed", seed, "The creature's seed")->required();
  cli.add_option("out", out, "The OBJ file to write")->required();
  cli.add_option("--triangles", triangles, "About this many triangles")->check(CLI::Range(100, 2000000));
  cli.add_flag("--plain", plain, "Without the parts as groups");
  cli.add_option("--turn", turn, "Turned by this many degrees about (0.3, 1, 0.2)");
  CLI11_PARSE(cli, argc, argv);
  try {
    mm::test::Creature c = mm::test::make_creature(seed, triangles);
    if (turn != 0) c = mm::test::turned(c, Eigen::Vector3d(0.3, 1, 0.2), turn);
    std::ofstream(out, std::ios::binary) << mm::test::creature_obj(c, !plain);
    std::cout << c.description << ": " << c.mesh->n_faces() << " triangles\n";
  } catch (const std::exception& e) {
    std::cerr << "write_creature: " << e.what() << "\n";
    return 1;
  }
}
