# The engine: the data model, the three modules and their backends, the loop. Qt Core only:
# no Widgets and no OpenSceneGraph, so it runs headless and its tests link no GUI library.
add_library(evlm_engine STATIC
    action.cpp action.h
    rigconfig.cpp rigconfig.h
    belief.cpp belief.h
    unexplained.cpp unexplained.h
    placespot.cpp placespot.h
    corrections.cpp corrections.h
    feedback.cpp feedback.h
    formalgoal.cpp formalgoal.h
    goaldescription.cpp
    knowledgebase.cpp knowledgebase.h
    logging.cpp logging.h
    loopworker.cpp loopworker.h
    jsonerror.h
    jsonread.cpp jsonread_p.h jsonreader.h
    framefiles.cpp framefiles.h
    http.cpp http.h
    jsontext.cpp jsontext.h
    modules.h
    modulestack.cpp modulestack.h
    utf8.cpp utf8.h
    names_p.h
    offline/geometricperception.cpp offline/geometricperception.h
    offline/surfacecolour.cpp offline/surfacecolour.h
    offline/graphvalidator.cpp offline/graphvalidator.h
    offline/believedstate.cpp offline/believedstate.h
    offline/grounding.cpp offline/grounding.h
    offline/symbolicplanner.cpp offline/symbolicplanner.h
    operatorgate.cpp operatorgate.h
    plan.cpp plan.h
    camera.h
    planverifier.cpp planverifier.h
    robot.cpp robot.h
    obstacles.cpp obstacles.h
    takeninstead.cpp takeninstead.h
    taskloop.cpp taskloop.h
    vlm/annotatedview.cpp vlm/annotatedview.h
    vlm/baselines.cpp vlm/baselines.h
    vlm/chatclient.cpp vlm/chatclient.h
    vlm/promptlibrary.cpp vlm/promptlibrary.h
    vlm/replaybackend.cpp vlm/replaybackend.h
    vlm/vlmmodules.cpp vlm/vlmmodules.h
    vlm/vlmperception.cpp vlm/vlmperception.h
    scenegraph.cpp scenegraph.h
    session/sessionevents.cpp session/sessionevents.h
    session/sessionreader.cpp session/sessionreader.h
    twin.cpp twin.h
    session/sessionwriter.cpp session/sessionwriter.h
)
target_include_directories(evlm_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evlm_engine
    PUBLIC Qt6::Core nlohmann_json::nlohmann_json Eigen3::Eigen evlm_opencv
    PRIVATE evlm_warnings CURL::libcurl)
# The shipped data (scenes, knowledge base, URDF); EVLM_RESOURCE_DIR overrides it at run time.
target_compile_definitions(evlm_engine PRIVATE
    EVLM_DEFAULT_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
    EVLM_DEFAULT_PROMPT_DIR="${PROJECT_SOURCE_DIR}/prompts")
