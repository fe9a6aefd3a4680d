<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="zh_CN">
<context>
    <name>evlm::widgets::MainWindow</name>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="16"/>
        <source>ExploreVLM Console</source>
        <translation>ExploreVLM 控制台</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="19"/>
        <source>No task is running. Panels for the camera, the scene graph and the plans will appear here.</source>
        <translation>当前没有运行的任务。相机、场景图和规划面板将显示在这里。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="28"/>
        <source>Ready</source>
        <translation>就绪</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="32"/>
        <source>&amp;File</source>
        <translation>文件(&amp;F)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="33"/>
        <source>&amp;Quit</source>
        <translation>退出(&amp;Q)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="37"/>
        <source>&amp;Help</source>
        <translation>帮助(&amp;H)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="38"/>
        <source>&amp;About ExploreVLM Console</source>
        <translation>关于 ExploreVLM 控制台(&amp;A)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="43"/>
        <source>About ExploreVLM Console</source>
        <translation>关于 ExploreVLM 控制台</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="44"/>
        <source>&lt;p&gt;&lt;b&gt;ExploreVLM Console&lt;/b&gt; %1&lt;/p&gt;&lt;p&gt;Closed-loop robot task planning with vision-language models: scene graph, dual-stage planner with self-reflection, and an execution validator after every step.&lt;/p&gt;</source>
        <translation>&lt;p&gt;&lt;b&gt;ExploreVLM 控制台&lt;/b&gt; %1&lt;/p&gt;&lt;p&gt;基于视觉语言模型的闭环机器人任务规划：场景图、带自我反思的双阶段规划器，以及每一步之后的执行验证器。&lt;/p&gt;</translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <location filename="../app/console/main.cpp" line="32"/>
        <source>ExploreVLM Console: watch and steer closed-loop robot task planning with vision-language models.</source>
        <translation>ExploreVLM 控制台：观察并引导基于视觉语言模型的闭环机器人任务规划。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="36"/>
        <source>Show this help and exit.</source>
        <translation>显示此帮助并退出。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="38"/>
        <source>Show the version.</source>
        <translation>显示版本。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="41"/>
        <source>User interface language: en or zh_CN (default: the system&apos;s language).</source>
        <translation>界面语言：en 或 zh_CN（默认：系统语言）。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="46"/>
        <source>Close the console after &lt;ms&gt; milliseconds (smoke tests).</source>
        <translation>在 &lt;ms&gt; 毫秒后关闭控制台（冒烟测试）。</translation>
    </message>
</context>
</TS>
