# a polar that returns NaN for bodies above a planform area (test fixture)
plugin: nan_polar
l_over_d: 2.5
angles: all
planform_above_m2: 0.0
