<?xml version="1.0"?>
<opencv_storage>
<cacti_mask>
  <layout>stack</layout>
  <frames>1</frames>
  <rows>1</rows>
  <cols>2</cols>
  <data type_id="opencv-matrix">
    <rows>1</rows>
    <cols>2</cols>
    <dt>d</dt>
    <data>0.5 0.25</data></data></cacti_mask>
</opencv_storage>
