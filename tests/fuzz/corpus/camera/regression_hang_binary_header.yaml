%Yø≤≥≈Œ—Àı-w: 3
   dt: d
  a:a-t d-
image_width: 640
+ı-w: 3
  3.ip0 dt: d
   :adta--
image_width: 640., 0.,EEEEEEEEEEEEEEEEEEEEEEEEEEEEEEEEEEEE 320i,