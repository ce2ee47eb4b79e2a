# markers: the paper's 2D prompt synthesis: one most-reliable 3D point per object, drawn on the image.
gw_add_stage(markers
  SOURCES markers.cpp annotate.cpp
  LINKS gw_core gw_segmentation gw_confidence opencv_core opencv_imgproc)
