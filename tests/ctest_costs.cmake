# Included by CTest after the discovered tests (CMakeLists.txt, TEST_INCLUDE_FILES): the longest
# tests start first, so that two cores finish together instead of one long test running alone at
# the end. CTest keeps its own measured costs after a run (Testing/Temporary/CTestCostData.txt);
# these are for a fresh build directory, as in CI. A name that is not a test here (another test
# spec, a renamed test) is ignored; the seconds are the sanitizer build's, as in the CI log.
foreach(name
    [=[golden: the smoke study's records are the recorded bits]=]                                  # 24 s
    [=[A realisation whose thread count changes as it runs gives the same bits as on one thread]=] # 18 s
    [=[The force loops' overlap guard measure is its definition's, for any number of threads]=]    # 17 s
    [=[A study raised from 2 to 4 realisations runs only the new ones and equals a fresh run]=]    # 17 s
    [=[Sphere-wall contacts get the same bits in a vector as one at a time]=]                       # 12 s
    [=[The contact response the servos read is the law's own, for pairs and walls]=]               # 11 s
    [=[Contact snapshots read by independent XML and base64 code match the records at their strains]=]
    [=[The per-step measurement passes give their definitions' bits]=]
    [=[A realisation interrupted at random moments and resumed gives the uninterrupted bits]=])
  set_tests_properties("${name}" PROPERTIES COST 500)
endforeach()
