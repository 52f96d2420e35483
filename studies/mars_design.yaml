# @package _global_
# Coupled evaluation of one design (or a CSV of designs with study.designs_csv=FILE):
#   aga-studio run +study=mars_design geometry.length_m=20 geometry.width_m=4.15 \
#     geometry.theta_deg=5 geometry.delta_deg=6 geometry.m=0.5 geometry.n=0.7 \
#     geometry.nose_radius_m=0.1 design.altitude_m=30000
defaults:
  - /geometry@_global_.geometry: power_law_waverider
  - /gas@_global_.gas: cea_equilibrium
  - /aerodynamics@_global_.aerodynamics: hab
  - /heating@_global_.heating: tauber_sutton
  - /dynamics@_global_.dynamics: equilibrium_glide
  - override /atmosphere@_global_.atmosphere: mars_paper_fit

study:
  name: mars_design
  runner: mars_design
  v_inf_minus_m_s: 10000.0            # paper section I
  approach_angle_deg: 102.0
  heliocentric_speed_m_s: ${planet.heliocentric_speed_m_s}
  vehicle_density_kg_m3: 80.0         # paper section IV
  alpha_deg: [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 13.0, 17.0, 22.0, 30.0]   # polar angles
  table_altitude_step_m: 250.0
  designs_csv: null

# The design: the geometry's design variables (set in the geometry block: geometry.length_m=...,
# or here with +design.NAME=VALUE) and the flight variables. The default geometry is the
# power-law waverider with Table 2 solution 1's l, w and r_n (configs/geometry); any geometry
# works, e.g. geometry=mesh_file geometry.path=body.stl geometry.nose_radius_m=0.1.
design:
  altitude_m: 30000.0   # Table 2 solution 1
