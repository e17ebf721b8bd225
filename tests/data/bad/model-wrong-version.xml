<?xml version="1.0" encoding="UTF-8"?>
<gpmgm-model version="3" stage="fit">
  <fit objective-start="1234.5" objective-end="-0.1" iterations="20" seed="7">
    <tool-version>test</tool-version>
  </fit>
  <sequences count="1">
    <seq action="walk" first="0" last="0" start="0" nframes="4" pos="0 0 0" heading="0"/>
  </sequences>
  <X rows="4" cols="2">
    <r>0.1 1e-300</r>
    <r>-0 0.3333333333333333</r>
    <r>1e+300 -2.5e-17</r>
    <r>123456789.123 -7</r>
  </X>
  <W n="3">-2.5e-17 123456789.123 -7</W>
  <theta>1 0.5 100</theta>
  <thetad>0.1 1 1 1000</thetad>
  <lambda>1.5</lambda>
</gpmgm-model>
