<?xml version="1.0"?>
<keyboard name="broken">
  <pose x="0.45" y="0.5"/>
  <button name="a" x="0" y="0" width="0"/>
</keyboard>
