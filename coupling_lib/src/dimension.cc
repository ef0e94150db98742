#include "fsi/dimension.hpp"

#include "fsi/case_file.hpp"

namespace fsi {

int read_dimension(const CaseFile& c) {
  const long d = c.get_int("dimension", 3);
  c.require(d == 2 || d == 3, "dimension",
            "expected 2 (a plane scene in the x-z plane, z up) or 3 (the default)");
  return static_cast<int>(d);
}

}  // namespace fsi
