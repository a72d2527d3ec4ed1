gaitlift_add_library(NAME gaitlift_io
  SRCS tracks_csv.cc csv_table.cc
  PUBLIC_LINK_LIBS gaitlift::core)
