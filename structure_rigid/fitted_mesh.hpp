// Body-fitted hexahedral meshes of rigid shapes ([structure] mesh = "fitted"), the alternative
// to voxels where the wetted surface must be smooth. The seed meshes its cylinder into
// conforming cells of about 10 mm (section 5.2: 4,200 cells); a voxelised cylinder is a stack
// of flat steps instead, and its flat bottom row (five 10 mm voxels: a 50 mm wide plate) slaps
// the water at the moment of entry with the acoustic pressure rho c V of a flat impact, which a
// circular section does not (cases/water_entry/README.md has the measurements).
#pragma once

#include "shapes.hpp"
#include "voxel_body.hpp"

namespace fsi::rigid {

/// An O-grid ("butterfly") mesh of a circular cylinder: in every cross-section a central square
/// of half-width R/2 split into n x n cells and four blocks of n x m cells between its edges and
/// the circle (nodes on the circle at equal angles, straight radial lines between), extruded
/// along the axis in layers of about h. n = round(pi R / (2 h)) keeps the cells on the circle
/// about h wide, m = round((R / 2) / h). Every cell is an interface cell. The
/// cells' volumes are exact for their straight-edged hexahedra (the section is a polygon of
/// 4 n sides inscribed in the circle).
VoxelBody fitted_cylinder(const Cylinder& c, double h);

}  // namespace fsi::rigid
