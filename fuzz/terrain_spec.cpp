// --terrain specs (flat, normal:mean=M,sd=S, uniform:lo=A,hi=B, ar1:mean=M,sd=S,rho=R): parsed,
// spelled back and parsed again to the same terrain, their quadrature and a few slopes drawn.
// file:PATH is left out: it would read whatever file the input names.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "saunter/sim/terrain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  if (spec.rfind("file", 0) == 0) return 0;
  for (bool need_sd : {true, false})
    saunter::fuzz::expect_refusal_or_success([&] {
      const saunter::Terrain t = saunter::Terrain::parse(spec, need_sd).resolve(0.078);
      const saunter::Terrain again = saunter::Terrain::parse(t.str(), need_sd).resolve(0.078);
      if (again.str() != t.str()) throw std::logic_error("spelled back differently: " + t.str() + " / " + again.str());
      saunter::TerrainStream s(t, 0.078, 1, 2);
      for (int k = 0; k < 8; ++k)
        if (!std::isfinite(s.next())) throw std::logic_error("a slope that is not finite from " + spec);
      if (t.independent()) (void)t.quadrature(8);
    });
  return 0;
}
