<?xml version="1.0"?>
<!-- BAD INPUT (not_a_urdf): XML, but an SDF world instead of a URDF robot -->
<sdf version="1.6"><world name="w"/></sdf>
