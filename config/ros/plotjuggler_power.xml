<?xml version='1.0' encoding='UTF-8'?>
<!-- PlotJuggler layout for power_estimator: File > Load layout, with a live node
     (ROS 2 topic subscriber) or the output bag of uav-power replay (MCAP). -->
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab tab_name="power_estimator" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.25;0.25;0.25;0.25" count="4">
     <DockArea name="power">
      <plot mode="TimeSeries" style="Lines">
       <curve name="/power/predicted/data" color="#1f77b4"/>
       <curve name="/power/adapted/data" color="#ff7f0e"/>
       <curve name="/power/measured/data" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="time left">
      <plot mode="TimeSeries" style="Lines">
       <curve name="/endurance/time_remaining/data" color="#1f77b4"/>
      </plot>
     </DockArea>
     <DockArea name="return margin">
      <plot mode="TimeSeries" style="Lines">
       <curve name="/endurance/return_margin/data" color="#1f77b4"/>
       <curve name="/mission/energy_remaining/data" color="#ff7f0e"/>
      </plot>
     </DockArea>
     <DockArea name="pack voltage">
      <plot mode="TimeSeries" style="Lines">
       <curve name="/mavros/battery/voltage" color="#1f77b4"/>
       <curve name="/battery/voltage_at_landing/data" color="#ff7f0e"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
</root>
