"""Ride: a loaded vehicle rolling over a curb or a road on a design's compliant wheels
(``docs/ride.md``).

- :mod:`~inwheel.ride.wheel_force`: the wheel as a force element, tabulated from the beam
  solver on a polar grid and interpolated; masses from the geometry;
- :mod:`~inwheel.ride.damping`: loss factors with their sources;
- :mod:`~inwheel.ride.roads`: road polylines (curb, bump, slab joints, ISO 8608) and the
  circle-vs-polyline contact;
- :mod:`~inwheel.ride.vehicle`: vehicle files; :mod:`~inwheel.ride.model`: the planar
  equations and their integration; :mod:`~inwheel.ride.run`: a ride beside rigid wheels and
  pneumatic tyres;
- :mod:`~inwheel.ride.iso2631`: ISO 2631-1 weighting, r.m.s., VDV;
  :mod:`~inwheel.ride.plot`: figures and the animation.
"""
