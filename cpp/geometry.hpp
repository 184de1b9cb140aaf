// String geometry: the sections top to bottom, their torsional properties, and
// the characteristic grid the wave solver runs on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace drillcpp {

// The [[section]] rows of the parameter table (cpp/params.def): the
// constructors (params.cpp) take every value not given from the table
// (length, od and id: NaN, required); none is written here.
struct SectionSpec {
  SectionSpec();
  SectionSpec(std::string name, double length, double od, double id, double shear_modulus, double density,
              double contact_radius, double polar_moment, double area);
  std::string name;
  double length, od, id, shear_modulus, density;  // m, m, m, Pa, kg/m^3
  double contact_radius;  // 0: od/2
  double polar_moment;    // 0: computed from od, id
  double area;            // 0: computed from od, id
  double youngs_modulus;  // E, Pa (axial waves); 0: the table's default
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

// The resolution of a grid: cells or cell_size (the parameter table's group
// "cells or cell_size_m" keeps a case's two exclusive; cell_size is used when set).
// Not a table row: the simulator's comes from the case, the observer's from
// its own settings.
struct GridRequest {
  int cells = 0;          // total cells requested (0: use cell_size)
  double cell_size = 0;   // metres (0: use cells)
  double sample_s = 0.01; // output interval; the internal step divides it
  // The table messages blame for the resolution ("numerics" for the case's
  // grid, "observer" for the observer's own cells): "<table>.cells",
  // "<table>.cell_size_m".
  std::string table = "numerics";
  // That table takes a cell size too (observer.cells has no cell_size_m):
  // a fix suggests one only then.
  bool takes_cell_size = true;
};

struct Grid {
  double dt = 0;             // internal step
  std::int64_t steps_per_sample = 1;  // sample_s = steps_per_sample * dt exactly
  int nodes = 0;             // sum over sections of cells + 1
  double length = 0;
  double travel_time = 0;    // sum L_i / c_i
  double dt_requested = 0;   // travel_time / requested cells (before the sample_s adjustment)
  // Warnings about the grid, one per line, each ending in '\n'; empty: none.
  // Grid more than 2x finer than requested (dt < dt_requested / 2), and any
  // section with |c_eff/c - 1| > kMaxSpeedDistortion (docs/NUMERICS.md).
  std::string warnings;
};

// |c_eff/c - 1| above this is reported in Grid::warnings. Guaranteed not to be
// exceeded by a section whose travel time is at least 5 steps.
constexpr double kMaxSpeedDistortion = 0.25;

// Picks dt from the requested resolution and sample_s, refuses a section
// shorter than one step (InputError naming it and the fixes), and assigns the
// cells of each section by cumulative rounding, so the grid's travel time to
// every junction is within half a step of sum L_i / c_i; per section
// |cells - L_i/(c_i dt)| < 1 (docs/NUMERICS.md).
Grid make_grid(std::vector<Section>& sections, const GridRequest& req);

// Cells of each section by cumulative rounding of the travel times on step dt
// (at least one each); sets cells, dx, c_eff, first_node; returns the node count.
int assign_cells(std::vector<Section>& sections, double dt);

// The axial copy of the sections (MODEL.md §12): the same Section layout
// with (J, G, zeta, c) -> (A, E, Z_a = A sqrt(E rho), c_a = sqrt(E / rho)),
// no contact radius, and its own cells on the same step dt (assign_cells);
// `axial` receives that grid (dt, nodes, length, sum L_i / c_a,i).
std::vector<Section> axial_sections(const std::vector<Section>& torsional, Grid& axial, double dt);

// The string's first torsional natural frequency (rad/s), undamped, with the
// top held (a stiff speed loop) and the bit free: the lowest frequency at
// which the sections' transfer matrices give no torque at the bit
// (docs/CONTROLLERS.md). 0 if none is found below 2000 quarter-wave modes.
double first_mode_omega(const std::vector<Section>& sections);

}  // namespace drillcpp
