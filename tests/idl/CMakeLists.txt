# Tests of idl/: the generated types and the sblimp::dds layer. Every test
# case runs as its own ctest process and joins its own domain: the
# executable's DDS_DOMAIN base plus a per-case offset (see each file's
# Offset enum). Domains used: 40..44 entity, 50..57 qos, 60..68 pubsub,
# 70..86 roundtrip (one per topic type), 89..91 domain_claim.

function(sblimp_idl_test NAME SOURCE DOMAIN)
  sblimp_add_gtest(NAME ${NAME} SOURCES ${SOURCE} LIBS sblimp::idl
    LABELS "unit;dds" DDS_DOMAIN ${DOMAIN})
endfunction()

sblimp_idl_test(idl_entity_test entity_test.cpp 40)
sblimp_idl_test(idl_qos_test qos_test.cpp 50)
sblimp_idl_test(idl_pubsub_test pubsub_test.cpp 60)
sblimp_idl_test(idl_roundtrip_test roundtrip_test.cpp 70)
sblimp_idl_test(idl_domain_claim_test domain_claim_test.cpp 89)
