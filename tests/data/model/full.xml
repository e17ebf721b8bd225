<?xml version="1.0" encoding="UTF-8"?>
<gpmgm-model version="2" stage="refit">
  <fit objective-start="1e+300" objective-end="0.3333333333333333" iterations="123" seed="4294967295">
    <command>gpmgm fit -o &quot;m &amp; n.xml&quot; &lt;in&gt;&#9;x&#10;y&#13;z</command>
    <tool-version>v0.1-été</tool-version>
  </fit>
  <skeleton name="test&lt;skel&gt;" joints="3" unit-m="0.0254" up="2" source="asf">
    <joint name="root" parent="-1" end-site="0" euler="bvh">
      <offset>0.1 -0 1e-300</offset>
      <axis>1 0 0 0 1 0 0 0 1</axis>
      <channels>Xposition Yposition Zposition Xrotation Yrotation Zrotation</channels>
    </joint>
    <joint name="knee" parent="0" end-site="0" euler="asf">
      <offset>0 17.25 0</offset>
      <axis>0.3333333333333333 1e+300 -2.5e-17 123456789.123 -7 0.6666666666666666 4.94065645841247e-324 0.3 -1e-05</axis>
      <channels>Xrotation Zrotation Yrotation length</channels>
      <limits>-0.3333333333333333 2.5 -inf 0.75 -inf inf -inf inf</limits>
    </joint>
    <joint name="knee_End" parent="1" end-site="1" euler="bvh">
      <offset>0 0 -3</offset>
      <axis>1 0 0 0 1 0 0 0 1</axis>
      <channels></channels>
    </joint>
  </skeleton>
  <layout nfull="5" frame-time="0.008333333333333333" traj-joint="0">
    <keep n="3">0 2 4</keep>
    <mean n="5">1e-300 -0 0.3333333333333333 1e+300 -2.5e-17</mean>
  </layout>
  <sequences count="2">
    <seq action="walk" source="data/walk &amp; &quot;run&quot;.bvh" first="1" last="4" start="0" nframes="4" pos="0.1 -0 1e+300" heading="3.141592653589793"/>
    <seq action="jog" source="" first="0" last="0" start="4" nframes="3" pos="0 0 0" heading="-0.3333333333333333"/>
  </sequences>
  <Y rows="7" cols="3">
    <r>-0 0.3333333333333333 123456789.123</r>
    <r>-2.5e-17 123456789.123 -7</r>
    <r>0.6666666666666666 4.94065645841247e-324 0.3</r>
    <r>-1e-05 123456789.123 -0.1</r>
    <r>-1e-300 0 -0.3333333333333333</r>
    <r>-123456789.123 2.5e-17 -123456789.123</r>
    <r>7 -0.6666666666666666 -4.94065645841247e-324</r>
  </Y>
  <X rows="7" cols="2">
    <r>4.94065645841247e-324 0.3</r>
    <r>-1e-05 1.7976931348623157e+308</r>
    <r>-0.1 -1e-300</r>
    <r>0 -0.3333333333333333</r>
    <r>-1e+300 2.5e-17</r>
    <r>-123456789.123 7</r>
    <r>-0.6666666666666666 -4.94065645841247e-324</r>
  </X>
  <W n="3">1e+300 2.5e-17 123456789.123</W>
  <theta>123456789.123 7 0.6666666666666666</theta>
  <thetad>1e-05 1.7976931348623157e+308 0.1 1e-300</thetad>
  <lambda>1.5</lambda>
  <endpoints count="2">
    <pair a="0" i="3" b="1" j="0" cost="0.25"/>
    <pair a="1" i="2" b="0" j="0" cost="0.3333333333333333"/>
  </endpoints>
  <constraints count="2">
    <pair r0="3" r1="4" weight="0.5"/>
    <pair r0="6" r1="0" weight="1e-300"/>
  </constraints>
  <candidates count="2">
    <candidate endpoint="0" from-offset="-1" to-offset="2" length="3" method="slerp">
      <poses rows="3" cols="3">
        <r>7 -0.6666666666666666 -4.94065645841247e-324</r>
        <r>-0.3 1e-05 -123456789.123</r>
        <r>0.1 1e-300 -0</r>
      </poses>
      <latent rows="3" cols="2">
        <r>1e+300 -2.5e-17</r>
        <r>123456789.123 -7</r>
        <r>0.6666666666666666 4.94065645841247e-324</r>
      </latent>
    </candidate>
    <candidate endpoint="1" from-offset="0" to-offset="2" length="2" method="gp">
      <poses rows="2" cols="3">
        <r>-0.6666666666666666 -4.94065645841247e-324 -0.3</r>
        <r>1e-05 -123456789.123 0.1</r>
      </poses>
      <latent rows="2" cols="2">
        <r>-2.5e-17 123456789.123</r>
        <r>-7 0.6666666666666666</r>
      </latent>
    </candidate>
  </candidates>
  <paths count="2">
    <path from="0" to="1" rank="0" cost="1.5">
      <nodes n="5">3 4 5 6 7</nodes>
      <points rows="5" cols="2">
        <r>-1e-300 0</r>
        <r>-0.3333333333333333 -1e+300</r>
        <r>2.5e-17 -123456789.123</r>
        <r>7 -0.6666666666666666</r>
        <r>-4.94065645841247e-324 -0.3</r>
      </points>
    </path>
    <path from="1" to="0" rank="1" cost="2">
      <nodes n="2">6 0</nodes>
      <points rows="0" cols="0"/>
    </path>
  </paths>
  <refit base="7">
    <Y rows="10" cols="3">
      <r>1e-05 -123456789.123 0.1</r>
      <r>1e-300 -0 0.3333333333333333</r>
      <r>123456789.123 -2.5e-17 123456789.123</r>
      <r>-7 0.6666666666666666 4.94065645841247e-324</r>
      <r>0.3 -1e-05 123456789.123</r>
      <r>-0.1 -1e-300 0</r>
      <r>-0.3333333333333333 -123456789.123 2.5e-17</r>
      <r>-123456789.123 7 -0.6666666666666666</r>
      <r>-4.94065645841247e-324 -0.3 1e-05</r>
      <r>-123456789.123 0.1 1e-300</r>
    </Y>
    <X rows="10" cols="2">
      <r>0.6666666666666666 4.94065645841247e-324</r>
      <r>0.3 -1e-05</r>
      <r>1.7976931348623157e+308 -0.1</r>
      <r>-1e-300 0</r>
      <r>-0.3333333333333333 -1e+300</r>
      <r>2.5e-17 -123456789.123</r>
      <r>7 -0.6666666666666666</r>
      <r>-4.94065645841247e-324 -0.3</r>
      <r>1e-05 -1.7976931348623157e+308</r>
      <r>0.1 1e-300</r>
    </X>
    <W n="3">2.5e-17 123456789.123 7</W>
    <theta>1e-300 0.5 0.3333333333333333</theta>
    <thetad>0.5 0.3333333333333333 1e+300 2.5e-17</thetad>
    <lambda>0.6666666666666666</lambda>
  </refit>
</gpmgm-model>
