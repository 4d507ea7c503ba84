# IMC EstimatedState (id 350): the vehicle's navigation estimate, every IMC field
# as the vehicle sent it, plus the absolute position computed by the bridge.
#
# header.stamp    = IMC header timestamp (vehicle time, Unix epoch).
# header.frame_id = "<vehicle>/ned": x/y/z are north/east/down offsets from the
#                   reference point (lat, lon, height) carried in this message.
std_msgs/Header header

# Reference point of the local NED frame (the vehicle may move it at any time).
float64 lat     # rad, WGS-84 latitude of the reference point
float64 lon     # rad, WGS-84 longitude of the reference point
float32 height  # m, height of the reference point above the WGS-84 ellipsoid

# Position offset from the reference point (NED).
float32 x  # m, north
float32 y  # m, east
float32 z  # m, down

# Attitude, SNAME convention (NED / body FRD).
float32 phi    # rad, roll
float32 theta  # rad, pitch
float32 psi    # rad, yaw (heading, 0 = north, clockwise positive)

# Body-frame (FRD) velocity.
float32 u  # m/s, surge
float32 v  # m/s, sway
float32 w  # m/s, heave

# Ground velocity in NED.
float32 vx  # m/s, north
float32 vy  # m/s, east
float32 vz  # m/s, down

# Body-frame angular rates.
float32 p  # rad/s, roll rate
float32 q  # rad/s, pitch rate
float32 r  # rad/s, yaw rate

float32 depth  # m, depth below the surface (negative = invalid)
float32 alt    # m, altitude above the seabed (negative = invalid)

# Absolute position of the vehicle, computed by the bridge from
# (lat, lon, height) + (x, y, z) with DUNE's WGS84::displace algorithm.
float64 latitude         # deg, WGS-84
float64 longitude        # deg, WGS-84
float64 absolute_height  # m, above the WGS-84 ellipsoid
