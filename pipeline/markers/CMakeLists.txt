# markers: the paper's 2D prompt synthesis: one most-reliable 3D point per object, drawn on the image.
gw_add_stage(markers
  USES core segmentation confidence
  SOURCES markers.cpp annotate.cpp
  LINKS opencv_core opencv_imgproc)
