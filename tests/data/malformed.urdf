<?xml version="1.0"?>
<!-- Not well-formed XML: <link> is never closed. -->
<robot name="malformed">
  <link name="base_link">
</robot>
