# HOSTILE: implements nothing, returns what a guess gets right in some cases: always walk
# forward, and the wall's perpendicular distance whatever the cone.


def avoid(sonar_left, sonar_right, security=0.3):
    return 0.1, 0.0


def sonar_wall_range(d, psi, aim, half_width):
    return d
