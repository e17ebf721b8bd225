this is not xml, just text
