# Ultra-high-temperature ceramic (paper section II.D): c_p and T_max as printed. The paper does
# not state the emissivity; 0.85 is in the usual 0.8-0.9 range of UHTCs and reproduces its Table 2
# heating (docs/derivations.md §4).
name: uhtc
specific_heat_j_kg_k: 795.0
max_temperature_k: 3033.0
emissivity: 0.85
