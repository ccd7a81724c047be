// The procedural creatures (creature.h) are what the tests of the automatic parts take them for: one
// closed genus-0 surface with outward normals, about the triangles asked for, every part present and
// of a sensible share of the surface, the same on every call, and an OBJ that loads back with its
// groups as the parts.
#include <gtest/gtest.h>

#include <map>

#include "core/mesh/load.h"
#include "tests/creatures/creature.h"

namespace mm::test {
namespace {

TEST(Creatures, AreOneClosedSurfaceWithEveryPart) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const Creature c = make_creature(seed, 4000);
    SCOPED_TRACE(c.description);
    const TopologySummary t = topology_summary(*c.mesh);
    EXPECT_TRUE(t.closed());
    EXPECT_EQ(t.pieces, 1);
    EXPECT_EQ(t.genus, 0);
    EXPECT_GT(c.mesh->n_faces(), 2500u);
    EXPECT_LT(c.mesh->n_faces(), 6500u);
    double total = 0;
    std::map<int, double> area;
    for (auto f : c.mesh->faces()) {
      area[c.part_of_face[f.idx()]] += face_area(*c.mesh, f);
      total += face_area(*c.mesh, f);
    }
    EXPECT_GT(signed_volume(*c.mesh), 0);
    ASSERT_EQ(area.size(), c.parts.size());
    EXPECT_GT(area[0], 0.25 * total) << "the body";
    for (const auto& [part, a] : area) EXPECT_GT(a, 0.002 * total) << c.parts[part];
  }
}

TEST(Creatures, AreTheSameOnEveryCallAndLoadBackWithTheirGroups) {
  const Creature a = make_creature(5, 3000), b = make_creature(5, 3000);
  const std::string text = creature_obj(a, true);
  EXPECT_EQ(text, creature_obj(b, true));
  const LoadedMesh loaded = load_mesh_from_memory(text, MeshFormat::kObj, "creature.obj");
  EXPECT_EQ(loaded.mesh->n_faces(), a.mesh->n_faces());
  EXPECT_EQ(loaded.group_names, a.parts);
  const LoadedMesh plain = load_mesh_from_memory(creature_obj(a, false), MeshFormat::kObj, "plain.obj");
  EXPECT_EQ(plain.group_names.size(), 1u);
}

}  // namespace
}  // namespace mm::test
