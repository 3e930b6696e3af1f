<?xml version="1.0"?>
<opencv_storage>
<keypoints>
  32. 24. 31. 90. 1.0e-3 0 -1 40.5 30.2 37.2 10. 2.0e-3 1 -1</keypoints>
</opencv_storage>
