# Any closed body from a LaWGS or STL file: geometry=mesh_file geometry.path=body.wgs
# The coupled evaluation (mars_design, mars_pareto) also needs geometry.nose_radius_m (m).
plugin: mesh_file
path: ???
region_map: null
nose_radius_m: null
