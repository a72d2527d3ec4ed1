image_width: 640
image_height: 480
f_mm: 7.06
dx_mm: 0.0076
dy_mm: 0.0077
u0_px: 322
v0_px: 232
