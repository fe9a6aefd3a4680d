# Writes a man page from a program's own --help text, so the two never differ.
#
#   cmake -DPROGRAM=path/to/explorevlm-cli -DNAME=explorevlm-cli -DVERSION=0.1.0
#         -DSUMMARY="one line" -DOUT=explorevlm-cli.1 -P manpage.cmake
#
# The program's --help is the page's description. When it lists commands ("Commands:" then
# "  name  summary" lines), each command's --help becomes a subsection, and a command whose usage
# line reads "NAME cmd a|b" gets one for each of a and b as well.

foreach(var PROGRAM NAME VERSION SUMMARY OUT)
    if(NOT DEFINED ${var})
        message(FATAL_ERROR "manpage.cmake: -D${var}=... is required")
    endif()
endforeach()

function(help_of out)
    execute_process(COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
                            ASAN_OPTIONS=detect_leaks=0 ${PROGRAM} ${ARGN} --help
                    OUTPUT_VARIABLE text ERROR_QUIET RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
        list(JOIN ARGN " " what)
        message(FATAL_ERROR "manpage.cmake: '${PROGRAM} ${what} --help' exited with ${rc}")
    endif()
    set(${out} "${text}" PARENT_SCOPE)
endfunction()

# Help text as roff: verbatim lines (.nf), with roff's escape and control characters escaped.
function(roff_of out text)
    string(REPLACE "\\" "\\e" text "${text}")
    string(REPLACE "-" "\\-" text "${text}")
    string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
    set(${out} ".nf\n${text}\n.fi\n" PARENT_SCOPE)
endfunction()

string(TOUPPER "${NAME}" title)
string(TIMESTAMP date "%Y-%m-%d" UTC) # SOURCE_DATE_EPOCH, when set, makes it reproducible
set(page ".TH ${title} 1 \"${date}\" \"${NAME} ${VERSION}\" \"ExploreVLM Console\"\n")
string(REPLACE "-" "\\-" name_roff "${NAME}")
string(APPEND page ".SH NAME\n${name_roff} \\- ${SUMMARY}\n")

help_of(top)
# The synopsis is the help's usage line.
string(REGEX MATCH "^Usage: ([^\n]*)" usage "${top}")
string(REPLACE "-" "\\-" usage "${CMAKE_MATCH_1}")
string(APPEND page ".SH SYNOPSIS\n${usage}\n")
roff_of(top_roff "${top}")
string(APPEND page ".SH DESCRIPTION\n${top_roff}")

# The commands, in the order the help lists them.
string(FIND "${top}" "\nCommands:\n" at)
if(at GREATER -1)
    string(SUBSTRING "${top}" ${at} -1 rest)
    string(FIND "${rest}" "\nOptions:" end)
    string(SUBSTRING "${rest}" 0 ${end} rest)
    string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" lines "${rest}")
    string(APPEND page ".SH COMMANDS\n")
    foreach(line IN LISTS lines)
        string(STRIP "${line}" command)
        help_of(text ${command})
        roff_of(text_roff "${text}")
        string(APPEND page ".SS ${command}\n${text_roff}")
        if(text MATCHES "^Usage: [^ ]+ ${command} ([a-z]+(\\|[a-z]+)+) ")
            string(REPLACE "|" ";" subs "${CMAKE_MATCH_1}")
            foreach(sub IN LISTS subs)
                help_of(text ${command} ${sub})
                roff_of(text_roff "${text}")
                string(APPEND page ".SS ${command} ${sub}\n${text_roff}")
            endforeach()
        endif()
    endforeach()
endif()

string(APPEND page ".SH FILES\n.TP\n.I <prefix>/share/explorevlm\n"
       "The shipped scenes, knowledge base, robot model, BDDL types, noise profiles and "
       "prompts; \\fBEVLM_RESOURCE_DIR\\fR and \\fBEVLM_PROMPT_BUILTIN_DIR\\fR point elsewhere.\n")
string(APPEND page ".SH SEE ALSO\n\\fBexplorevlm\\fR(1), \\fBexplorevlm\\-cli\\fR(1)\n")
file(WRITE "${OUT}" "${page}")
