<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quadmanip_examples</name>
  <version>0.1.0</version>
  <description>An example control law of our own behind the quadmanip Controller interface (a cascaded PD with gravity feed-forward), and a plain rclpy node that runs it.</description>
  <maintainer email="maintainers@quadmanip.org">quadmanip maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>quadmanip_control</exec_depend>
  <exec_depend>quadmanip_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>quadmanip_bringup</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
