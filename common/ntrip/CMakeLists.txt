# ntrip/: NTRIP text shared by the caster (ldrn_server/ntrip) and the station's push (pure).
ldrn_library(ldrn_ntrip_text SOURCES http_text.cpp push.cpp DEPS ldrn_gnss fmt::fmt)
ldrn_test(ntrip_text_test SOURCES tests/push_test.cpp DEPS ldrn_ntrip_text LABELS unit)
