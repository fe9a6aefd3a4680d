# The engine: the data model, the three modules and their backends, the loop. Qt Core only:
# no Widgets and no OpenSceneGraph, so it runs headless and its tests link no GUI library.
add_library(evlm_engine STATIC
    action.cpp action.h
    feedback.cpp feedback.h
    jsonerror.h
    jsonread.cpp jsonread_p.h
    jsontext.cpp jsontext.h
    names_p.h
    plan.cpp plan.h
    planverifier.cpp planverifier.h
    scenegraph.cpp scenegraph.h
)
target_include_directories(evlm_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_engine
    PUBLIC Qt6::Core nlohmann_json::nlohmann_json
    PRIVATE evlm_warnings Eigen3::Eigen evlm_opencv CURL::libcurl)
