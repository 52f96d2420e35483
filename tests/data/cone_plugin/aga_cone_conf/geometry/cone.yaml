# a sharp circular cone (test fixture)
plugin: cone
length_m: 6.0
half_angle_deg: 12.0
nose_radius_m: 0.1
n_around: 48
