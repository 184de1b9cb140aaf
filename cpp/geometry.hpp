// String geometry: the sections top to bottom, their torsional properties, and
// the characteristic grid the wave solver runs on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace drillcpp {

struct SectionSpec {
  std::string name;
  double length = 0, od = 0, id = 0, shear_modulus = 0, density = 0;
  double contact_radius = 0;  // 0: default od/2
  double polar_moment = 0;    // 0: computed from od, id
  double area = 0;            // 0: computed from od, id
};

// One section on the grid. Nodes first_node .. first_node + cells (inclusive);
// consecutive sections each own their end nodes, so a junction appears twice.
struct Section {
  SectionSpec spec;
  double J = 0, A = 0, r_o = 0;
  double c = 0;      // physical wave speed sqrt(G/rho)
  double zeta = 0;   // torsional impedance J sqrt(G rho), N m s/rad
  int cells = 0;
  double dx = 0;     // length / cells
  double c_eff = 0;  // dx / dt: the speed at which the grid carries the waves
  double x_top = 0;  // measured from the top drive
  int first_node = 0;
  int last_node() const { return first_node + cells; }
  double travel_time() const { return spec.length / c; }
  // Inertia per unit length used by the source step: zeta / c_eff, so that a
  // stuck string holds exactly the friction gradient (docs/NUMERICS.md).
  double inertia_per_length() const { return zeta / c_eff; }
};

// "section[i] (name)": how messages name the i-th section.
std::string section_field(std::size_t i, const SectionSpec& s);
// Validates one section given as the i-th (field names in messages).
void validate_section(std::size_t i, const SectionSpec& s);
// Validates the section list and derives the torsional properties.
std::vector<Section> make_sections(const std::vector<SectionSpec>& specs);

struct GridRequest {
  int cells = 0;          // total cells requested (0: use cell_size)
  double cell_size = 0;   // metres (0: use cells)
  double sample_s = 0.01; // output interval; the internal step divides it
};

struct Grid {
  double dt = 0;             // internal step
  std::int64_t steps_per_sample = 1;  // sample_s = steps_per_sample * dt exactly
  int nodes = 0;             // sum over sections of cells + 1
  double length = 0;
  double travel_time = 0;    // sum L_i / c_i
  std::string warnings;      // about the grid, one per line ("" if none)
};

// Picks dt and the cells of each section (cumulative rounding, so the grid's
// total travel time is within half a step of sum L_i / c_i at every junction).
Grid make_grid(std::vector<Section>& sections, const GridRequest& req);

}  // namespace drillcpp
