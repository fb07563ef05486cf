<?xml version="1.0" encoding="UTF-8"?>
<!-- Session files and run journals of RingAlign, told apart from other JSON by
     the "format" field every RingAlign file writes first. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-ringalign-session">
    <comment>RingAlign measurement session</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="io.github.ringalign.RingAlign"/>
    <magic priority="80">
      <match type="string" value="&quot;format&quot;: &quot;ringalign-session&quot;" offset="0:64"/>
      <match type="string" value="&quot;format&quot;:&quot;ringalign-session&quot;" offset="0:64"/>
    </magic>
    <glob pattern="*.ringalign.json"/>
  </mime-type>
  <mime-type type="application/x-ringalign-journal">
    <comment>RingAlign run journal (a run that was cut off)</comment>
    <sub-class-of type="text/plain"/>
    <generic-icon name="io.github.ringalign.RingAlign"/>
    <magic priority="80">
      <match type="string" value="{&quot;format&quot;:&quot;ringalign-journal&quot;" offset="0"/>
    </magic>
    <glob pattern="*.journal"/>
  </mime-type>
</mime-info>
