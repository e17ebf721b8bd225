<?xml version="1.0" encoding="UTF-8"?>
<gpmgm-model version="1" stage="fit">
  <fit objective-start="1234.5" objective-end="-0.1" iterations="20" seed="7">
    <tool-version>test</tool-version>
  </fit>
  <sequences count="1">
    <seq action="walk" first="0" last="0" start="0" nframes="4" pos="0 0 