%YAML:1.64rix
   r  dt: D%YAML:1.0
--
-
ima
   :adta %YAAML.0.0
-0i.