<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="zh_CN">
<context>
    <name>BuiltRig</name>
    <message>
        <location filename="../app/console/rigview.cpp" line="37"/>
        <source>The rig could not be built: %1. Pick a shipped scene and the simulated robot in Settings, or fix the scene file (resources/scenes/README.md describes the format), or the UR&apos;s address and port offset.</source>
        <translation>无法建立设备组：%1。请在设置中选择自带场景和仿真机器人，或修正场景文件（格式见 resources/scenes/README.md），或修正 UR 的地址和端口偏移。</translation>
    </message>
    <message>
        <location filename="../app/console/rigview.cpp" line="43"/>
        <source>The simulated camera could not start: %1</source>
        <translation>仿真相机无法启动：%1</translation>
    </message>
    <message>
        <location filename="../app/console/rigview.cpp" line="56"/>
        <source>The camera could not give a frame: %1</source>
        <translation>相机无法提供图像帧：%1</translation>
    </message>
</context>
<context>
    <name>ConsoleDialogs</name>
    <message>
        <location filename="../app/console/dialogs.cpp" line="28"/>
        <source>The language changes at the next start of the console.</source>
        <translation>语言将在控制台下次启动时更改。</translation>
    </message>
    <message>
        <location filename="../app/console/dialogs.cpp" line="31"/>
        <source>The VLM modules are chosen but cannot run yet: %1.</source>
        <translation>已选择 VLM 模块，但尚无法运行：%1。</translation>
    </message>
    <message>
        <location filename="../app/console/dialogs.cpp" line="40"/>
        <source>No folder for your prompts is set; choose one in Settings.</source>
        <translation>尚未设置您的提示词文件夹；请在设置中选择。</translation>
    </message>
</context>
<context>
    <name>ConsoleSettings</name>
    <message>
        <location filename="../widgets/consolesettings.cpp" line="110"/>
        <source>no VLM endpoint URL is set; enter one in Settings</source>
        <translation>未设置 VLM 端点 URL；请在设置中填写</translation>
    </message>
    <message>
        <location filename="../widgets/consolesettings.cpp" line="118"/>
        <source>the %1 endpoint needs an API key: enter it in Settings or set $%2</source>
        <translation>%1 端点需要 API 密钥：请在设置中填写，或设置 $%2</translation>
    </message>
    <message>
        <location filename="../widgets/consolesettings.cpp" line="128"/>
        <source>(none)</source>
        <translation>（无）</translation>
    </message>
</context>
<context>
    <name>DetectorLine</name>
    <message>
        <location filename="../app/console/rigview.cpp" line="202"/>
        <source>%1: not asked yet</source>
        <translation>%1：尚未请求</translation>
    </message>
    <message numerus="yes">
        <location filename="../app/console/rigview.cpp" line="204"/>
        <source>%1: %n instance(s) in %2 ms</source>
        <translation>
            <numerusform>%1：%2 毫秒内 %n 个实例</numerusform>
        </translation>
    </message>
    <message>
        <location filename="../app/console/rigview.cpp" line="208"/>
        <source>; %1</source>
        <translation>；%1</translation>
    </message>
    <message>
        <location filename="../app/console/rigview.cpp" line="211"/>
        <source>Prompt: %1</source>
        <translation>提示词：%1</translation>
    </message>
    <message>
        <location filename="../app/console/rigview.cpp" line="215"/>
        <source>Answer: %1</source>
        <translation>回答：%1</translation>
    </message>
</context>
<context>
    <name>QObject</name>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="40"/>
        <source>This module does not fill {{%1}}</source>
        <translation>此模块不填充 {{%1}}</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="34"/>
        <source>Browse…</source>
        <translation>浏览…</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="41"/>
        <source>Scenes (*.json)</source>
        <translation>场景 (*.json)</translation>
    </message>
</context>
<context>
    <name>RunAssembler</name>
    <message>
        <location filename="../app/console/runassembler.cpp" line="85"/>
        <source>The session cannot be recorded (%1); the run goes on unrecorded. Choose another session folder in Settings.</source>
        <translation>无法录制会话（%1）；本次运行将不录制。请在设置中选择其他会话文件夹。</translation>
    </message>
</context>
<context>
    <name>evlm::console::CalibrationController</name>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="89"/>
        <source>a chessboard of %1 x %2 inner corners (%3 x %4 squares of %5 mm)</source>
        <translation>一块 %1 x %2 个内角点的棋盘格（%3 x %4 个 %5 毫米的方格）</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="131"/>
        <source>The console does not move this robot to poses: move it by hand (freedrive) and capture each view.</source>
        <translation>控制台不会把此机器人移动到位姿：请手动（自由驱动）移动并逐个采集视图。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="167"/>
        <source>Capturing…</source>
        <translation>正在采集…</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="173"/>
        <source>View %1 kept: the board&apos;s %2 corners found.</source>
        <translation>已保留视图 %1：找到标定板的 %2 个角点。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="178"/>
        <source> The robot gives no tool pose: this view serves the intrinsics only.</source>
        <translation> 机器人未给出工具位姿：此视图仅用于内参。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="190"/>
        <source>Moving the arm through the proposed poses…</source>
        <translation>正在让机械臂依次经过建议的位姿…</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="209"/>
        <source>Solving…</source>
        <translation>正在求解…</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="232"/>
        <source>Could not write %1.</source>
        <translation>无法写入 %1。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="237"/>
        <source>Saved %1: Settings › Camera and detector uses it from the next rig.</source>
        <translation>已保存 %1：设置 › 相机与检测器将从下一个装置起使用它。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="251"/>
        <source>%1 waits: %2 is still on its way.</source>
        <translation>%1 需等待：%2 仍在进行中。</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="264"/>
        <source>view %1: %2 corners%3</source>
        <translation>视图 %1：%2 个角点%3</translation>
    </message>
    <message>
        <location filename="../app/console/calibrationcontroller.cpp" line="267"/>
        <source>, with the tool&apos;s pose</source>
        <translation>，含工具位姿</translation>
    </message>
</context>
<context>
    <name>evlm::console::ConsoleSession</name>
    <message>
        <location filename="../app/console/consolesession.cpp" line="126"/>
        <source>A task is running; stop it before loading another scene.</source>
        <translation>有任务正在运行；请先停止，再加载其他场景。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="154"/>
        <source>Connecting the rig</source>
        <translation>正在连接设备组</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="180"/>
        <source>simulated, connected</source>
        <translation>仿真，已连接</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="225"/>
        <source>The new settings apply from the next run.</source>
        <translation>新设置将从下一次运行开始生效。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="289"/>
        <source>The last run is still ending; try again in a moment.</source>
        <translation>上一次运行仍在结束中；请稍后再试。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="181"/>
        <source>connected</source>
        <translation>已连接</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="130"/>
        <source>The console is still connecting to the robot; wait until the robot panel says how it went.</source>
        <translation>控制台仍在连接机器人；请等待机器人面板显示连接结果。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="149"/>
        <source>Connecting to the UR at %1…</source>
        <translation>正在连接位于 %1 的 UR…</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="150"/>
        <source>Opening the camera and asking the detector for a first look…</source>
        <translation>正在打开相机并请检测器先看一眼…</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="168"/>
        <source>No rig: the banner says why.</source>
        <translation>没有设备组：原因见横幅。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="177"/>
        <source>Connected to %1.</source>
        <translation>已连接到 %1。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="194"/>
        <source>Before trusting this rig: %1.</source>
        <translation>信任此装置之前：%1。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="195"/>
        <source>Calibrate…</source>
        <translation>标定…</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="265"/>
        <source>The console is still connecting to the robot; run once the robot panel says it is connected.</source>
        <translation>控制台仍在连接机器人；请在机器人面板显示已连接后再运行。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="269"/>
        <source>No rig to run on: the robot and camera in Settings could not be built (the banner said why). Choose the simulated robot and camera, or fix the scene.</source>
        <translation>没有可运行的设备：无法构建设置中的机器人和相机（原因见横幅）。请选择仿真机器人和相机，或修正场景。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="275"/>
        <source>The settings describe a rig this build cannot drive: %1.</source>
        <translation>设置描述的设备本版本无法驱动：%1。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="279"/>
        <source>The VLM backends cannot run: %1 (%2). Or choose the offline backends in Settings.</source>
        <translation>VLM 后端无法运行：%1（%2）。也可以在设置中选择离线后端。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="319"/>
        <source>Running &quot;%1&quot; with %2</source>
        <translation>正在运行“%1”，使用 %2</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="348"/>
        <source>That step no longer waits for a decision.</source>
        <translation>该步骤已不再等待决定。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="355"/>
        <source>No question waits for an answer.</source>
        <translation>没有等待回答的问题。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="399"/>
        <source>Finished (%1) after %2 steps. The simulator&apos;s true state: the scene&apos;s goal is %3.</source>
        <translation>已结束（%1），共 %2 步。仿真器真实状态：场景目标%3。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="402"/>
        <source>reached</source>
        <translation>已达成</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="402"/>
        <source>not reached</source>
        <translation>未达成</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="408"/>
        <source>A task is running; stop it before calibrating the camera.</source>
        <translation>有任务正在运行；标定相机前请先停止它。</translation>
    </message>
    <message>
        <location filename="../app/console/consolesession.cpp" line="412"/>
        <source>No rig to calibrate: the robot and camera in Settings could not be built; the banner said why.</source>
        <translation>没有可标定的装置：无法按设置构建机器人和相机；横幅已说明原因。</translation>
    </message>
</context>
<context>
    <name>evlm::console::ControllerPresenter</name>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="55"/>
        <source>Power on</source>
        <translation>上电</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="57"/>
        <source>Brake release</source>
        <translation>释放制动器</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="60"/>
        <source>Unlock protective stop</source>
        <translation>解除保护性停止</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="77"/>
        <source>UR5 at %1</source>
        <translation>位于 %1 的 UR5</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="78"/>
        <source>connecting…</source>
        <translation>正在连接…</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="80"/>
        <source>connecting to %1 (dashboard %2, RTDE %3, ...)</source>
        <translation>正在连接 %1（仪表板 %2，RTDE %3，……）</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="89"/>
        <source>none</source>
        <translation>无</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="89"/>
        <location filename="../app/console/controllerpresenter.cpp" line="135"/>
        <source>not connected</source>
        <translation>未连接</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="110"/>
        <source>the controller&apos;s speed slider (below)</source>
        <translation>控制器的速度滑块（见下方）</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="131"/>
        <source>lost: %1</source>
        <translation>连接丢失：%1</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="132"/>
        <source>connected, ready to move</source>
        <translation>已连接，可以运动</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="133"/>
        <source>connected, not ready to move (robot %1, safety %2)</source>
        <translation>已连接，尚不能运动（机器人 %1，安全 %2）</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="152"/>
        <source>%1 failed: %2</source>
        <translation>%1 失败：%2</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="161"/>
        <source>%1 waits: %2 is still on its way.</source>
        <translation>%1 需等待：%2 仍在进行中。</translation>
    </message>
    <message>
        <location filename="../app/console/controllerpresenter.cpp" line="165"/>
        <source>%1…</source>
        <translation>%1…</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::ApprovalPanel</name>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="160"/>
        <source>Scrub through the twin&apos;s preview of the step in the 3D view</source>
        <translation>在三维视图中拖动浏览数字孪生对该步骤的预演</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="161"/>
        <source>Replay preview</source>
        <translation>重放预演</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="163"/>
        <source>Play the step on the twin again in the 3D view (the robot does not move)</source>
        <translation>在三维视图中于数字孪生上重新演示该步骤（机器人不会移动）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="212"/>
        <source>Approve</source>
        <translation>批准</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="213"/>
        <source>Edit…</source>
        <translation>编辑…</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="214"/>
        <source>Skip</source>
        <translation>跳过</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="215"/>
        <source>Insert…</source>
        <translation>插入…</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="225"/>
        <source>Stop (Esc)</source>
        <translation>停止（Esc）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="241"/>
        <source>Step %1 waits for your approval (%2 stage)</source>
        <translation>第 %1 步等待您的批准（%2 阶段）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="245"/>
        <source>Sub-goal: %1</source>
        <translation>子目标：%1</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="248"/>
        <source>The plan verifier found nothing wrong.</source>
        <translation>计划验证器未发现问题。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="256"/>
        <source>No twin preview for this step.</source>
        <translation>该步骤没有数字孪生预演。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="260"/>
        <source>Twin preview: reachable, no collision; %1</source>
        <translation>孪生预演：可达，无碰撞；%1</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="262"/>
        <source>the gripper ends empty.</source>
        <translation>夹爪最终为空。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="263"/>
        <source>the gripper ends holding %1.</source>
        <translation>夹爪最终夹持 %1。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="266"/>
        <source>Twin preview: it could not play this step.</source>
        <translation>孪生预演：无法演示该步骤。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="268"/>
        <source>Twin preview: UNREACHABLE. You may still edit the step.</source>
        <translation>孪生预演：不可达。您仍可编辑该步骤。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="269"/>
        <source>Twin preview: it expects a failure.</source>
        <translation>孪生预演：预计会失败。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="270"/>
        <source>Twin preview: COLLISION on the way.</source>
        <translation>孪生预演：途中会发生碰撞。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="297"/>
        <source>No step waits for approval.</source>
        <translation>没有等待批准的步骤。</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="350"/>
        <source>Edit step %1</source>
        <translation>编辑第 %1 步</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="351"/>
        <source>Insert a step before step %1</source>
        <translation>在第 %1 步之前插入一步</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::CalibrationWizard</name>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="18"/>
        <source>Calibrate camera</source>
        <translation>标定相机</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="21"/>
        <source>Fix %1 to the gripper, its squares facing the camera. Let the console move the arm through the poses it proposes, or move the arm by hand (freedrive) and capture each pose: 10 or more views, the board tilted different ways and seen in different parts of the image. Then solve: the colour camera&apos;s intrinsics from the board&apos;s corners, and the camera&apos;s pose on the robot (hand-eye) from the views with the tool&apos;s pose.</source>
        <translation>把%1固定在夹爪上，方格朝向相机。让控制台带机械臂经过它建议的位姿，或手动（自由驱动）移动机械臂并逐个采集：10 个以上视图，标定板朝不同方向倾斜，并出现在图像的不同位置。然后求解：由标定板角点得到彩色相机内参，由带工具位姿的视图得到相机在机器人上的位姿（手眼标定）。</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="34"/>
        <source>No view yet</source>
        <translation>尚无视图</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="39"/>
        <source>Views</source>
        <translation>视图</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="41"/>
        <source>Move through the proposed poses</source>
        <translation>依次经过建议的位姿</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="43"/>
        <source>Capture this view</source>
        <translation>采集此视图</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="45"/>
        <source>Remove the selected view</source>
        <translation>删除所选视图</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="46"/>
        <source>Stop the arm</source>
        <translation>停止机械臂</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="48"/>
        <source>Stops the arm at once (not a safety function: the pendant&apos;s emergency stop is)</source>
        <translation>立即停止机械臂（这不是安全功能：示教器上的急停才是）</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="52"/>
        <source>Estimate lens distortion</source>
        <translation>估计镜头畸变</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="53"/>
        <source>Solve the camera&apos;s pose on the robot (hand-eye)</source>
        <translation>求解相机在机器人上的位姿（手眼标定）</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="57"/>
        <source>Solve</source>
        <translation>求解</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="59"/>
        <source>Save as the rig&apos;s calibration…</source>
        <translation>保存为装置的标定…</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="85"/>
        <source>Save the calibration</source>
        <translation>保存标定</translation>
    </message>
    <message>
        <location filename="../widgets/calibrationwizard.cpp" line="87"/>
        <source>Calibration (*.json)</source>
        <translation>标定文件 (*.json)</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::CameraView</name>
    <message>
        <location filename="../widgets/cameraview.cpp" line="143"/>
        <source>No camera frame yet. Press Run to start the task; the camera&apos;s view appears here.</source>
        <translation>尚无相机画面。按“运行”开始任务，相机画面将显示在这里。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::ControllerPanel</name>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="38"/>
        <location filename="../widgets/controllerpanel.cpp" line="131"/>
        <source>not connected</source>
        <translation>未连接</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="62"/>
        <source>The controller&apos;s speed slider (target speed fraction); it starts low, as on the pendant</source>
        <translation>控制器的速度滑块（目标速度比例）；与示教器一样从低速开始</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="66"/>
        <source>Controller</source>
        <translation>控制器</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="67"/>
        <source>Robot mode</source>
        <translation>机器人模式</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="68"/>
        <source>Safety mode</source>
        <translation>安全模式</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="69"/>
        <source>Safety bits</source>
        <translation>安全状态位</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="70"/>
        <source>Runtime</source>
        <translation>运行状态</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="71"/>
        <source>Status</source>
        <translation>状态</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="72"/>
        <source>Speed slider</source>
        <translation>速度滑块</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="73"/>
        <source>Effective speed</source>
        <translation>实际速度</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="74"/>
        <source>Last RTDE packet</source>
        <translation>最近的 RTDE 数据包</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="77"/>
        <source>Power on</source>
        <translation>上电</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="79"/>
        <source>Brake release</source>
        <translation>释放制动器</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="81"/>
        <source>Unlock protective stop</source>
        <translation>解除保护性停止</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="83"/>
        <source>Allowed 5 s after the stop, once you confirm that its cause was inspected</source>
        <translation>停止 5 秒后、并确认已检查原因，方可解除</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="90"/>
        <source>I inspected the cause of the protective stop</source>
        <translation>我已检查保护性停止的原因</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="108"/>
        <source>Stop (Esc) is not a safety function: the pendant&apos;s emergency stop is.</source>
        <translation>停止（Esc）不是安全功能：示教器上的急停才是。</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="113"/>
        <source>Controller messages</source>
        <translation>控制器消息</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="144"/>
        <source>none set</source>
        <translation>均未置位</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="147"/>
        <source>powered off, no program</source>
        <translation>未上电，无程序</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="150"/>
        <source>slider %1, effective %2 (scaling %3)</source>
        <translation>滑块 %1，实际 %2（缩放 %3）</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="157"/>
        <source>stream lost: %1</source>
        <translation>数据流丢失：%1</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="160"/>
        <source>none yet</source>
        <translation>尚无</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="162"/>
        <source>%1 ms ago</source>
        <translation>%1 毫秒前</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="164"/>
        <source>no packet for %1 s</source>
        <translation>已 %1 秒无数据包</translation>
    </message>
    <message>
        <location filename="../widgets/controllerpanel.cpp" line="217"/>
        <source>robot %1, safety %2, runtime %3</source>
        <translation>机器人 %1，安全 %2，运行 %3</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::FeedbackView</name>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="57"/>
        <source>Filter: any text (an object, a reason…)</source>
        <translation>筛选：任意文本（物体、原因…）</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="60"/>
        <source>All verdicts</source>
        <translation>全部判定</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="61"/>
        <source>Yes only</source>
        <translation>仅“是”</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="62"/>
        <source>No only</source>
        <translation>仅“否”</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="63"/>
        <location filename="../widgets/feedbackview.cpp" line="94"/>
        <source>Copy</source>
        <translation>复制</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="64"/>
        <source>Copy the selected rows, or all visible rows, as tab-separated text</source>
        <translation>以制表符分隔文本复制所选行（未选择时复制全部可见行）</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="71"/>
        <source>#</source>
        <translation>#</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="71"/>
        <source>Stage</source>
        <translation>阶段</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="71"/>
        <source>Step</source>
        <translation>单步</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="71"/>
        <source>Decision</source>
        <translation>决定</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="72"/>
        <source>Robot</source>
        <translation>机器人</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="72"/>
        <source>Verdict</source>
        <translation>判定</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="72"/>
        <source>Reason</source>
        <translation>原因</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="72"/>
        <source>Feedback</source>
        <translation>反馈</translation>
    </message>
    <message>
        <location filename="../widgets/feedbackview.cpp" line="73"/>
        <source>Seconds</source>
        <translation>秒</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::MainWindow</name>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="44"/>
        <source>ExploreVLM Console</source>
        <translation>ExploreVLM 控制台</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="341"/>
        <source>Ready</source>
        <translation>就绪</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="108"/>
        <source>&amp;File</source>
        <translation>文件(&amp;F)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="62"/>
        <source>Dismiss</source>
        <translation>关闭</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="110"/>
        <source>&amp;Open a recorded session…</source>
        <translation>打开录制的会话(&amp;O)…</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="114"/>
        <source>Open &amp;benchmark results…</source>
        <translation>打开基准测试结果(&amp;B)…</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="117"/>
        <source>&amp;Reset the scene</source>
        <translation>重置场景(&amp;R)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="120"/>
        <source>&amp;Settings…</source>
        <translation>设置(&amp;S)…</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="123"/>
        <source>&amp;Prompts…</source>
        <translation>提示词(&amp;P)…</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="126"/>
        <source>&amp;Quit</source>
        <translation>退出(&amp;Q)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="130"/>
        <source>&amp;Edit</source>
        <translation>编辑(&amp;E)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="131"/>
        <source>&amp;Undo graph correction</source>
        <translation>撤销图修正(&amp;U)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="134"/>
        <source>&amp;Redo graph correction</source>
        <translation>重做图修正(&amp;R)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="140"/>
        <source>Goal</source>
        <translation>目标</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="143"/>
        <source>Goal: </source>
        <translation>目标：</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="150"/>
        <source>Type the task, e.g. Put the fruits into the drawer containing only fruits</source>
        <translation>输入任务，例如：Put the fruits into the drawer containing only fruits</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="152"/>
        <source>The goal in plain words; earlier goals and the scene&apos;s own are in the list</source>
        <translation>用自然语言描述的目标；列表中有以前的目标和场景自带的目标</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="162"/>
        <source>Approve every step: nothing moves until you approve it</source>
        <translation>逐步批准：未经您批准，机器人不会动作</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="166"/>
        <source>Mode: %1</source>
        <translation>模式：%1</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="174"/>
        <source>Run</source>
        <translation>运行</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="177"/>
        <source>Run the task (Ctrl+R)</source>
        <translation>运行任务（Ctrl+R）</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="182"/>
        <source>Type a goal first, or pick the scene&apos;s own from the list.</source>
        <translation>请先输入目标，或从列表中选择场景自带的目标。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="189"/>
        <source>Pause</source>
        <translation>暂停</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="193"/>
        <source>Hold the next step until you resume (Ctrl+P)</source>
        <translation>在您继续之前暂停下一步（Ctrl+P）</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="198"/>
        <source>Step</source>
        <translation>单步</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="201"/>
        <source>While paused, let exactly one step run (Ctrl+T)</source>
        <translation>暂停时只执行一步（Ctrl+T）</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="203"/>
        <source>Stop</source>
        <translation>停止</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="211"/>
        <source>&amp;Run</source>
        <translation>运行(&amp;R)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="219"/>
        <source>&amp;Tools</source>
        <translation>工具(&amp;T)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="221"/>
        <source>&amp;Calibrate camera…</source>
        <translation>标定相机(&amp;C)…</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="223"/>
        <source>The camera&apos;s intrinsics and its pose on the robot, with a chessboard on the gripper</source>
        <translation>用夹爪上的棋盘格标定相机内参及其在机器人上的位姿</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="225"/>
        <source>&amp;Help</source>
        <translation>帮助(&amp;H)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="226"/>
        <source>&amp;About ExploreVLM Console</source>
        <translation>关于 ExploreVLM 控制台(&amp;A)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="238"/>
        <source>Scene graph</source>
        <translation>场景图</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="244"/>
        <source>Robot</source>
        <translation>机器人</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="245"/>
        <source>The 3D view of the simulated world appears here.</source>
        <translation>仿真世界的三维视图将显示在这里。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="250"/>
        <source>3D scene</source>
        <translation>三维场景</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="251"/>
        <source>Plan</source>
        <translation>计划</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="259"/>
        <source>Step approval</source>
        <translation>步骤批准</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="261"/>
        <source>Feedback</source>
        <translation>反馈</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="262"/>
        <source>Recorded session</source>
        <translation>录制的会话</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="266"/>
        <source>&amp;View</source>
        <translation>视图(&amp;V)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="267"/>
        <source>&amp;Layouts</source>
        <translation>布局(&amp;L)</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="275"/>
        <source>Camera: masks</source>
        <translation>相机：掩码</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="276"/>
        <source>Camera: boxes</source>
        <translation>相机：边框</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="277"/>
        <source>Camera: labels</source>
        <translation>相机：标签</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="278"/>
        <source>Camera: the detector&apos;s scores</source>
        <translation>相机：检测器的分数</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="288"/>
        <source>Camera: zoom in</source>
        <translation>相机：放大</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="290"/>
        <source>Camera: zoom out</source>
        <translation>相机：缩小</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="292"/>
        <source>Camera: fit</source>
        <translation>相机：适应窗口</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="299"/>
        <source>Idle</source>
        <translation>空闲</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="301"/>
        <source>Steps: 0</source>
        <translation>步数：0</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="302"/>
        <source>VLM: no calls</source>
        <translation>VLM：无调用</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="306"/>
        <source>Cancel call</source>
        <translation>取消调用</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="314"/>
        <location filename="../widgets/mainwindow.cpp" line="758"/>
        <source>%1 call in flight: %2 s</source>
        <translation>%1 调用进行中：%2 秒</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="376"/>
        <source>Approve every step</source>
        <translation>逐步批准</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="378"/>
        <source>Approve steps on marked objects</source>
        <translation>批准涉及标记物体的步骤</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="380"/>
        <source>Autonomous</source>
        <translation>自主</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="386"/>
        <source>ExploreVLM Console — %1</source>
        <translation>ExploreVLM 控制台 — %1</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="392"/>
        <source>The scene&apos;s own goal</source>
        <translation>场景自带的目标</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="612"/>
        <location filename="../widgets/mainwindow.cpp" line="648"/>
        <location filename="../widgets/mainwindow.cpp" line="655"/>
        <source>Running</source>
        <translation>运行中</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="656"/>
        <source>Running: %1</source>
        <translation>运行中：%1</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="632"/>
        <source>Waiting for your approval of step %1</source>
        <translation>等待您批准第 %1 步</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="633"/>
        <source>Step %1 waits: %2 — Approve (Ctrl+Return), Edit (Ctrl+E), Skip (Ctrl+K), Insert (Ctrl+I) or Stop (Esc)</source>
        <translation>第 %1 步等待中：%2 — 批准（Ctrl+Return）、编辑（Ctrl+E）、跳过（Ctrl+K）、插入（Ctrl+I）或停止（Esc）</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="643"/>
        <source>Paused before step %1</source>
        <translation>已在第 %1 步之前暂停</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="645"/>
        <source>Paused before %1: press Step for one step, or Pause again to resume</source>
        <translation>已在 %1 之前暂停：按“单步”执行一步，或再次按“暂停”继续</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="606"/>
        <location filename="../widgets/mainwindow.cpp" line="610"/>
        <source>Steps: %1</source>
        <translation>步数：%1</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="207"/>
        <source>Stop the robot and the run now (Esc). Not a safety function: the pendant&apos;s emergency stop is.</source>
        <translation>立即停止机器人和本次运行（Esc）。这不是安全功能：示教器上的急停才是。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="666"/>
        <source>Finished: %1</source>
        <translation>已结束：%1</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="668"/>
        <source>Finished after %1 steps: %2</source>
        <translation>%1 步后结束：%2</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="671"/>
        <source>Done in %1 steps: %2</source>
        <translation>%1 步完成：%2</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="674"/>
        <source>Stopped after %1 steps. The robot holds still; press Run to go on from here, or File › Reset the scene to start over.</source>
        <translation>%1 步后已停止。机器人保持静止；按“运行”从此处继续，或通过 文件 › 重置场景 重新开始。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="679"/>
        <source>The planner judges the goal impossible: %1. Check the goal&apos;s wording and the scene graph, then run again.</source>
        <translation>规划器判断目标无法实现：%1。请检查目标的表述和场景图，然后重新运行。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="685"/>
        <source>The run hit its limit (%1). Look at the feedback for steps that keep failing; raise the limit in Settings if the task is long.</source>
        <translation>运行达到上限（%1）。请在反馈中查看反复失败的步骤；如果任务较长，请在设置中提高上限。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="690"/>
        <source>The robot faulted: %1. Clear the fault on the robot, then reset the scene or run again.</source>
        <translation>机器人故障：%1。请清除机器人上的故障，然后重置场景或重新运行。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="695"/>
        <source>The planner could not go on: %1. Nothing was executed for it. Check the goal, the VLM settings or the prompts, then run again.</source>
        <translation>规划器无法继续：%1。未因此执行任何动作。请检查目标、VLM 设置或提示词，然后重新运行。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="700"/>
        <source>Perception failed: %1. Nothing moved. Check the camera and the VLM settings, or switch perception to offline in Settings.</source>
        <translation>感知失败：%1。机器人未动作。请检查相机和 VLM 设置，或在设置中将感知切换为离线。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="705"/>
        <source>The validator could not judge the last step: %1. Nothing moved after it. Check the VLM settings or the validator&apos;s prompt, or switch the validator to offline in Settings, then run again.</source>
        <translation>验证器无法判断上一步：%1。此后没有任何动作。请检查 VLM 设置或验证器的提示词，或在设置中将验证器切换为离线，然后重新运行。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="711"/>
        <source>The validator could not tell whether the last step worked: %1. Look at the camera, correct the scene graph if it is wrong, and press Run to go on from here.</source>
        <translation>验证器无法判断上一步是否成功：%1。请查看相机画面，如场景图有误请更正，然后按“运行”从此处继续。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="717"/>
        <source>The planner gave up on a step that kept failing: %1. The goal may still be reachable: look at why the step fails (the feedback), fix the scene or the robot, and press Run to go on from here.</source>
        <translation>规划器放弃了一个反复失败的步骤：%1。目标可能仍可达成：查看该步骤失败的原因（反馈），修正场景或机器人，然后按“运行”从这里继续。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="742"/>
        <source>VLM: %1 calls, %2 + %3 tokens, $%4</source>
        <translation>VLM：%1 次调用，%2 + %3 个 token，$%4</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="798"/>
        <source>Quit while a task runs?</source>
        <translation>任务运行中，确定退出？</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="799"/>
        <source>A task is running. Quitting stops the robot and ends the run.</source>
        <translation>有任务正在运行。退出将停止机器人并结束运行。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="815"/>
        <source>Open a recorded session</source>
        <translation>打开录制的会话</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="838"/>
        <source>Open benchmark results (a bench tables folder)</source>
        <translation>打开基准测试结果（bench tables 输出的文件夹）</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="858"/>
        <source>A task is running; stop it before opening a recorded session.</source>
        <translation>有任务正在运行；请先停止，再打开录制的会话。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="868"/>
        <source>Showing a recorded session: step through it in the Recorded session panel. Press Run to work on the live scene again.</source>
        <translation>正在显示录制的会话：请在“录制的会话”面板中逐步查看。按“运行”回到实时场景。</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="874"/>
        <source>About ExploreVLM Console</source>
        <translation>关于 ExploreVLM 控制台</translation>
    </message>
    <message>
        <location filename="../widgets/mainwindow.cpp" line="875"/>
        <source>&lt;p&gt;&lt;b&gt;ExploreVLM Console&lt;/b&gt; %1&lt;/p&gt;&lt;p&gt;Closed-loop robot task planning with vision-language models: scene graph, dual-stage planner with self-reflection, and an execution validator after every step.&lt;/p&gt;</source>
        <translation>&lt;p&gt;&lt;b&gt;ExploreVLM 控制台&lt;/b&gt; %1&lt;/p&gt;&lt;p&gt;基于视觉语言模型的闭环机器人任务规划：场景图、带自我反思的双阶段规划器，以及每一步之后的执行验证器。&lt;/p&gt;</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::PlanView</name>
    <message>
        <location filename="../widgets/planview.cpp" line="34"/>
        <location filename="../widgets/planview.cpp" line="72"/>
        <source>No plan yet.</source>
        <translation>尚无计划。</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="46"/>
        <source>Stage / step</source>
        <translation>阶段 / 步骤</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="46"/>
        <source>Verifier</source>
        <translation>验证器</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="57"/>
        <source>Planner&apos;s reasoning</source>
        <translation>规划器的推理</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="80"/>
        <source>The planner judges the goal impossible: %1</source>
        <translation>规划器判断目标无法实现：%1</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="85"/>
        <source>The planner judges the goal reached: no stage left.</source>
        <translation>规划器判断目标已达成：没有剩余阶段。</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="88"/>
        <source>Information is missing: the explore stage runs first.</source>
        <translation>缺少信息：先执行探索阶段。</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="90"/>
        <source>Nothing to explore: the complete stage runs.</source>
        <translation>无需探索：执行完成阶段。</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="98"/>
        <source>Explore — sub-goal: %1</source>
        <translation>探索阶段 — 子目标：%1</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="99"/>
        <source>Complete — sub-goal: %1</source>
        <translation>完成阶段 — 子目标：%1</translation>
    </message>
    <message>
        <location filename="../widgets/planview.cpp" line="116"/>
        <source>A placeholder: exploration decides this object.</source>
        <translation>占位符：由探索决定此物体。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::PromptEditor</name>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="110"/>
        <location filename="../widgets/prompteditor.cpp" line="246"/>
        <location filename="../widgets/prompteditor.cpp" line="254"/>
        <source>Prompts</source>
        <translation>提示词</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="139"/>
        <source>Save</source>
        <translation>保存</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="140"/>
        <source>Reset to default</source>
        <translation>恢复默认</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="230"/>
        <source>%1: your version, in %2.</source>
        <translation>%1：您的版本，位于 %2。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="231"/>
        <source>%1: the built-in text.</source>
        <translation>%1：内置文本。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="233"/>
        <source>Differs from the built-in text (right).</source>
        <translation>与内置文本不同（见右侧）。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="236"/>
        <source>Unknown placeholders: %1 — the module cannot fill them and the call would fail; it fills %2.</source>
        <translation>未知占位符：%1 — 模块无法填充，调用将失败；它能填充的是 %2。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="247"/>
        <source>No folder for your prompts is set; choose one in Settings.</source>
        <translation>尚未设置您的提示词文件夹；请在设置中选择。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="255"/>
        <source>%1 could not be written: %2. Nothing was changed.</source>
        <translation>无法写入 %1：%2。未做任何更改。</translation>
    </message>
    <message>
        <location filename="../widgets/prompteditor.cpp" line="262"/>
        <source>Saved; the next %1 call uses it.</source>
        <translation>已保存；下一次 %1 调用将使用它。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::ResultsWindow</name>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="21"/>
        <source>Benchmark results</source>
        <translation>基准测试结果</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="32"/>
        <source>Tables and charts</source>
        <translation>表格与图表</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="37"/>
        <source>Every cell</source>
        <translation>全部单元格</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="46"/>
        <source>%1 holds no tables.md and tables.json: open the folder that explorevlm-cli bench tables --out wrote (or bench merge --out).</source>
        <translation>%1 中没有 tables.md 和 tables.json：请打开 explorevlm-cli bench tables --out（或 bench merge --out）写入的文件夹。</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="54"/>
        <source>%1 cannot be read (%2): run bench tables again to rewrite it.</source>
        <translation>无法读取 %1（%2）：请重新运行 bench tables 以重写它。</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="65"/>
        <source>table</source>
        <translation>表</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="65"/>
        <source>task</source>
        <translation>任务</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="65"/>
        <source>method</source>
        <translation>方法</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="66"/>
        <source>ablation</source>
        <translation>消融</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="66"/>
        <source>trials</source>
        <translation>试验次数</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="66"/>
        <source>success</source>
        <translation>成功率</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="67"/>
        <source>95 % low</source>
        <translation>95 % 下限</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="67"/>
        <source>95 % high</source>
        <translation>95 % 上限</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="67"/>
        <source>paper</source>
        <translation>论文</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="68"/>
        <source>mean steps</source>
        <translation>平均步数</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="68"/>
        <source>planner calls</source>
        <translation>规划器调用</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="68"/>
        <source>validator calls</source>
        <translation>验证器调用</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="69"/>
        <source>s per trial</source>
        <translation>每次试验秒数</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="69"/>
        <source>USD per trial</source>
        <translation>每次试验费用（美元）</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="91"/>
        <source>%1: %2 trials are still missing (other shards); the figures count the trials done. Settings: %3</source>
        <translation>%1：仍缺少 %2 次试验（其他分片）；数字只统计已完成的试验。设置：%3</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="96"/>
        <source>%1: every trial done. Settings: %2</source>
        <translation>%1：所有试验已完成。设置：%2</translation>
    </message>
    <message>
        <location filename="../widgets/resultswindow.cpp" line="98"/>
        <source>Benchmark results: %1</source>
        <translation>基准测试结果：%1</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::RobotStatusView</name>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="22"/>
        <source>none</source>
        <translation>无</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="23"/>
        <source>not connected</source>
        <translation>未连接</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="25"/>
        <location filename="../widgets/robotstatusview.cpp" line="74"/>
        <source>open, empty</source>
        <translation>张开，空</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="32"/>
        <source>Robot</source>
        <translation>机器人</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="33"/>
        <source>Connection</source>
        <translation>连接</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="34"/>
        <source>Mode</source>
        <translation>模式</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="35"/>
        <source>Gripper</source>
        <translation>夹爪</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="36"/>
        <source>Speed</source>
        <translation>速度</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="37"/>
        <source>Joints (°)</source>
        <translation>关节（°）</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="63"/>
        <source>instant (no motion shown)</source>
        <translation>立即（不显示动作）</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="64"/>
        <source>%1× real time</source>
        <translation>%1 倍实时速度</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="73"/>
        <source>closed on %1</source>
        <translation>夹住 %1</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="73"/>
        <source>an object</source>
        <translation>一个物体</translation>
    </message>
    <message>
        <location filename="../widgets/robotstatusview.cpp" line="75"/>
        <source>%1 % closed, empty</source>
        <translation>闭合 %1 %，空</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::SceneGraphView</name>
    <message>
        <location filename="../widgets/graphview.cpp" line="139"/>
        <source>The scene graph appears after the first frame.</source>
        <translation>场景图将在第一帧之后显示。</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="313"/>
        <source>Held by the gripper, out of view; last seen in frame %1</source>
        <translation>由夹爪握持，不在视野内；最后一次见于第 %1 帧</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="314"/>
        <source>Remembered, not seen now; last seen in frame %1</source>
        <translation>记忆中的物体，当前未看到；最后一次见于第 %1 帧</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="323"/>
        <source>Steps on it need approval</source>
        <translation>涉及它的步骤需要批准</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="398"/>
        <source>Edit %1…</source>
        <translation>编辑 %1…</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="400"/>
        <source>Add a relation from %1…</source>
        <translation>添加从 %1 出发的关系…</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="403"/>
        <source>Remove %1</source>
        <translation>删除 %1</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="411"/>
        <source>Unmark %1 (no approval needed)</source>
        <translation>取消标记 %1（无需批准）</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="412"/>
        <source>Mark %1: steps on it need approval</source>
        <translation>标记 %1：涉及它的步骤需要批准</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="416"/>
        <source>Remove the relation &quot;%1&quot;</source>
        <translation>删除关系“%1”</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="423"/>
        <source>Add an object…</source>
        <translation>添加物体…</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="424"/>
        <source>Fit the graph to the panel</source>
        <translation>使图适应面板</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="438"/>
        <location filename="../widgets/graphview.cpp" line="478"/>
        <source>Correct %1</source>
        <translation>修正 %1</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="443"/>
        <source>not applicable</source>
        <translation>不适用</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="444"/>
        <source>open</source>
        <translation>打开</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="445"/>
        <source>closed</source>
        <translation>关闭</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="448"/>
        <source>key=value; key=value</source>
        <translation>键=值; 键=值</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="449"/>
        <location filename="../widgets/graphview.cpp" line="495"/>
        <source>Category</source>
        <translation>类别</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="450"/>
        <location filename="../widgets/graphview.cpp" line="496"/>
        <source>Colour</source>
        <translation>颜色</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="451"/>
        <source>State</source>
        <translation>状态</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="452"/>
        <source>Attributes</source>
        <translation>属性</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="479"/>
        <source>The category must be one word (letters, digits, _ or -), such as &quot;apple&quot;. Nothing was changed.</source>
        <translation>类别必须是一个词（字母、数字、_ 或 -），例如“apple”。未做任何更改。</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="488"/>
        <source>Add an object the camera missed</source>
        <translation>添加相机漏检的物体</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="491"/>
        <source>one word, e.g. spoon_1</source>
        <translation>一个词，例如 spoon_1</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="494"/>
        <source>Id</source>
        <translation>标识</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="506"/>
        <source>Add an object</source>
        <translation>添加物体</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="507"/>
        <source>The id and the category must each be one word, and the id must be new. Nothing was added.</source>
        <translation>标识和类别都必须是一个词，且标识不能重复。未添加任何内容。</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="516"/>
        <source>Add a relation from %1</source>
        <translation>添加从 %1 出发的关系</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="528"/>
        <source>%1 is</source>
        <translation>%1 位于</translation>
    </message>
    <message>
        <location filename="../widgets/graphview.cpp" line="529"/>
        <source>of / to</source>
        <translation>参照物</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::SceneView3D</name>
    <message>
        <location filename="../widgets/sceneview3d.cpp" line="218"/>
        <source>Drag to orbit, right-drag or wheel to zoom, middle-drag to pan, Space: home</source>
        <translation>拖动旋转，右键拖动或滚轮缩放，中键拖动平移，空格：回到初始视角</translation>
    </message>
    <message>
        <location filename="../widgets/sceneview3d.cpp" line="258"/>
        <source>The 3D view cannot render: %1. Run scripts/setup.sh to install Mesa&apos;s EGL driver.</source>
        <translation>三维视图无法渲染：%1。请运行 scripts/setup.sh 安装 Mesa 的 EGL 驱动。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::SessionPlayer</name>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="53"/>
        <source>No session open. File › Open a recorded session…</source>
        <translation>未打开会话。文件 › 打开录制的会话…</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="61"/>
        <source>The first plan</source>
        <translation>第一个计划</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="62"/>
        <source>One step back</source>
        <translation>后退一步</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="63"/>
        <source>One step on</source>
        <translation>前进一步</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="64"/>
        <source>The end of the run</source>
        <translation>运行结束</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="88"/>
        <source>%1 is not a recorded session: it has no events.jsonl. Sessions are the folders the console writes under the sessions folder of the settings.</source>
        <translation>%1 不是录制的会话：其中没有 events.jsonl。会话是控制台在设置中的会话文件夹下写入的文件夹。</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="99"/>
        <source>The session cannot be read: %1</source>
        <translation>无法读取会话：%1</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="116"/>
        <source>%1 holds no events.</source>
        <translation>%1 中没有事件。</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="150"/>
        <source>Session %1: %2 — &quot;%3&quot;, %4</source>
        <translation>会话 %1：%2 — “%3”，%4</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="151"/>
        <source>unknown scene</source>
        <translation>未知场景</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="152"/>
        <source>did not finish (cut short)</source>
        <translation>未完成（中途中断）</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="205"/>
        <source>Position 0 of %1: the first plan</source>
        <translation>位置 0/%1：第一个计划</translation>
    </message>
    <message>
        <location filename="../widgets/sessionplayer.cpp" line="206"/>
        <source>Position %1 of %2: after step %3</source>
        <translation>位置 %1/%2：第 %3 步之后</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::SettingsDialog</name>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="55"/>
        <source>Settings</source>
        <translation>设置</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="64"/>
        <source>Simulated UR5 with Robotiq 2F-85</source>
        <translation>仿真 UR5（配 Robotiq 2F-85）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="65"/>
        <source>UR5 (CB3 or e-Series) with Robotiq 2F-85 at an address</source>
        <translation>指定地址的 UR5（CB3 或 e-Series）及 Robotiq 2F-85</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="69"/>
        <source>The controller&apos;s address; 127.0.0.1 for explorevlm-cli ur-emulator on this machine</source>
        <translation>控制器的地址；本机上的 explorevlm-cli ur-emulator 为 127.0.0.1</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="74"/>
        <source>Added to every port of the controller (RTDE 30004, dashboard 29999, ...): 0 for a real UR5, the emulator&apos;s --port-offset otherwise</source>
        <translation>加到控制器的每个端口上（RTDE 30004、仪表板 29999……）：真实 UR5 为 0，否则为仿真器的 --port-offset</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="81"/>
        <source>The speed slider when the console connects; the robot panel changes it while the arm runs</source>
        <translation>控制台连接时的速度滑块；机械臂运行时可在机器人面板中调整</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="83"/>
        <source>Power on and release the brakes after connecting</source>
        <translation>连接后上电并释放制动器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="87"/>
        <source>Simulated RealSense D435</source>
        <translation>仿真 RealSense D435</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="158"/>
        <source>Probability that a GRASP or OPEN fails in the simulator (the paper&apos;s experiments use 0.5)</source>
        <translation>仿真器中 GRASP 或 OPEN 失败的概率（论文实验使用 0.5）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="177"/>
        <source>0 runs primitives instantly; 1 is real time; 0.25 four times faster</source>
        <translation>0 表示基元立即完成；1 为实时；0.25 为四倍速</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="181"/>
        <source>Robot</source>
        <translation>机器人</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="182"/>
        <source>UR5 address</source>
        <translation>UR5 地址</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="183"/>
        <source>UR5 port offset</source>
        <translation>UR5 端口偏移</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="184"/>
        <source>Speed slider at connect</source>
        <translation>连接时的速度滑块</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="201"/>
        <source>Camera</source>
        <translation>相机</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="186"/>
        <source>Scene</source>
        <translation>场景</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="88"/>
        <source>RealSense D435 through V4L2 (colour and depth)</source>
        <translation>通过 V4L2 的 RealSense D435（彩色与深度）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="90"/>
        <source>USB webcam (colour only, no depth)</source>
        <translation>USB 摄像头（仅彩色，无深度）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="91"/>
        <source>Recorded frames in a folder</source>
        <translation>文件夹中录制的帧</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="93"/>
        <source>empty: the D435 or webcam found (explorevlm-cli cameras lists them)</source>
        <translation>留空：使用找到的 D435 或摄像头（explorevlm-cli cameras 会列出）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="95"/>
        <source>RealSense: COLOUR,DEPTH device nodes (/dev/video4,/dev/video2); webcam: its node; recorded frames: the folder render or a session wrote</source>
        <translation>RealSense：彩色,深度 设备节点（/dev/video4,/dev/video2）；摄像头：其设备节点；录制的帧：render 或会话写出的文件夹</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="99"/>
        <source>none: typical D435 values, the camera&apos;s pose unknown</source>
        <translation>无：使用 D435 典型值，相机位姿未知</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="101"/>
        <source>Tools › Calibrate camera writes it; a UR does not move on what a real camera sees until its pose is measured</source>
        <translation>由 工具 › 标定相机 写出；在测得相机位姿之前，UR 不会依据真实相机所见而移动</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="111"/>
        <source>The simulated camera&apos;s and detector&apos;s imperfections: none (exact), d435 (a RealSense D435 and GroundedSAM2 as a lab sees them), harsh, or the path of a JSON profile (resources/noise/README.md)</source>
        <translation>模拟相机和检测器的误差：none（精确）、d435（实验室中 RealSense D435 与 GroundedSAM2 的表现）、harsh，或 JSON 配置文件的路径（resources/noise/README.md）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="116"/>
        <source>Simulated (the simulated camera&apos;s instance masks)</source>
        <translation>模拟（模拟相机的实例掩码）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="118"/>
        <source>GroundedSAM2-style server</source>
        <translation>GroundedSAM2 风格的服务器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="119"/>
        <source>Roboflow Inference: Grounding DINO + SAM 2</source>
        <translation>Roboflow Inference：Grounding DINO + SAM 2</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="121"/>
        <source>Roboflow Inference: YOLO-World + SAM 2</source>
        <translation>Roboflow Inference：YOLO-World + SAM 2</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="123"/>
        <source>VLM grounding (boxes; masks from box and depth)</source>
        <translation>VLM 定位（检测框；掩码由检测框与深度得到）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="130"/>
        <source>Qwen2.5-VL: pixels of the image as the model resized it</source>
        <translation>Qwen2.5-VL：模型缩放后图像的像素坐标</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="132"/>
        <source>Qwen2-VL: 0 to 1000 on both axes</source>
        <translation>Qwen2-VL：两个轴均为 0 到 1000</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="134"/>
        <source>Qwen3-VL: 0 to 1000 on both axes</source>
        <translation>Qwen3-VL：两个轴均为 0 到 1000</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="138"/>
        <source>The environment variable that holds the detector server&apos;s API key; the key itself is never stored</source>
        <translation>保存检测服务器 API 密钥的环境变量；密钥本身从不保存</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="187"/>
        <source>Failure injection</source>
        <translation>故障注入</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="188"/>
        <source>Failure profile</source>
        <translation>故障配置</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="168"/>
        <source>Which failures the simulator injects: paper (a GRASP or OPEN fails at the rate above and nothing moves), lab (also objects dropped on the way that land where they fall, places off the spot, the neighbour taken, doors that swing shut, bottles knocked over), harsh, or the path of a JSON profile (resources/failures/README.md)</source>
        <translation>模拟器注入哪些故障：paper（GRASP 或 OPEN 按上面的概率失败，物体不动）、lab（还有搬运途中掉落并落在其下落之处的物体、放置偏离目标位置、抓错相邻物体、门松手后自行关上、瓶子被碰倒）、harsh，或 JSON 配置文件的路径（resources/failures/README.md）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="189"/>
        <source>Time scale</source>
        <translation>时间比例</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="190"/>
        <source>Step limit</source>
        <translation>步数上限</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="193"/>
        <source>never</source>
        <translation>从不</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="194"/>
        <source>The offline planner gives up when one step fails this many times in a row (the run ends as gave_up, not impossible)</source>
        <translation>同一步骤连续失败这么多次时离线规划器放弃（运行以 gave_up 结束，而不是 impossible）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="196"/>
        <source>Give up on a step after</source>
        <translation>步骤连续失败多少次后放弃</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="197"/>
        <source>Robot and scene</source>
        <translation>机器人与场景</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="202"/>
        <source>Device or folder</source>
        <translation>设备或文件夹</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="203"/>
        <source>Calibration file</source>
        <translation>标定文件</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="204"/>
        <source>Perception noise</source>
        <translation>感知噪声</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="205"/>
        <source>Detector</source>
        <translation>检测器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="206"/>
        <source>Detector URL</source>
        <translation>检测器 URL</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="207"/>
        <source>Grounding model</source>
        <translation>定位模型</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="208"/>
        <source>Box format</source>
        <translation>检测框格式</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="210"/>
        <source>Box threshold</source>
        <translation>检测框阈值</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="211"/>
        <source>Text threshold</source>
        <translation>文本阈值</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="212"/>
        <source>Camera and detector</source>
        <translation>相机与检测器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="219"/>
        <source>Offline: geometry from masks and depth</source>
        <translation>离线：根据掩码和深度计算几何</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="220"/>
        <source>VLM: annotated image and detections</source>
        <translation>VLM：标注图像和检测结果</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="223"/>
        <source>Offline: symbolic dual-stage planner</source>
        <translation>离线：符号化双阶段规划器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="224"/>
        <source>VLM: dual-stage planner with self-reflection</source>
        <translation>VLM：带自我反思的双阶段规划器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="225"/>
        <source>VLM baseline: VILA-like</source>
        <translation>VLM 基线：类 VILA</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="226"/>
        <source>VLM baseline: ReplanVLM-like</source>
        <translation>VLM 基线：类 ReplanVLM</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="229"/>
        <source>Offline: graph comparison</source>
        <translation>离线：图比较</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="230"/>
        <source>VLM: execution validator</source>
        <translation>VLM：执行验证器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="232"/>
        <source>JSON</source>
        <translation>JSON</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="233"/>
        <source>Compact text (fewer tokens)</source>
        <translation>紧凑文本（更少 token）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="234"/>
        <source>Scene perception</source>
        <translation>场景感知</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="235"/>
        <source>Task planner</source>
        <translation>任务规划器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="236"/>
        <source>Execution validator</source>
        <translation>执行验证器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="237"/>
        <source>Graph in prompts</source>
        <translation>提示词中的图</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="238"/>
        <source>Modules</source>
        <translation>模块</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="252"/>
        <source>empty: read from the environment variable below</source>
        <translation>留空：从下面的环境变量读取</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="253"/>
        <source>Show</source>
        <translation>显示</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="272"/>
        <source>GPT-4o: server openai, URL empty, model gpt-4o, key from platform.openai.com.&lt;br&gt;vLLM: server vllm, URL http://127.0.0.1:8000/v1, the served model&apos;s name.&lt;br&gt;Ollama: server ollama, URL http://127.0.0.1:11434/v1, e.g. qwen2.5vl.&lt;br&gt;The key is kept in your settings file (readable by you only), never in sessions or logs.</source>
        <translation>GPT-4o：服务器 openai，URL 留空，模型 gpt-4o，密钥来自 platform.openai.com。&lt;br&gt;vLLM：服务器 vllm，URL http://127.0.0.1:8000/v1，填写所服务模型的名称。&lt;br&gt;Ollama：服务器 ollama，URL http://127.0.0.1:11434/v1，例如 qwen2.5vl。&lt;br&gt;密钥保存在您的设置文件中（仅您可读），绝不写入会话或日志。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="278"/>
        <source>Server</source>
        <translation>服务器</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="279"/>
        <source>Base URL</source>
        <translation>基础 URL</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="280"/>
        <source>Model</source>
        <translation>模型</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="281"/>
        <source>API key</source>
        <translation>API 密钥</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="415"/>
        <source>The UR5 at %1 (ports +%2), watched by the simulated camera: an emulated UR&apos;s scene (explorevlm-cli ur-emulator --scene).</source>
        <translation>位于 %1 的 UR5（端口 +%2），由模拟相机观察：一个仿真 UR 的场景（explorevlm-cli ur-emulator --scene）。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="420"/>
        <source>The UR5 at %1 (ports +%2) with the lab&apos;s camera; it needs the calibration file with the camera&apos;s measured pose.</source>
        <translation>位于 %1 的 UR5（端口 +%2），使用实验室相机；它需要包含已测相机位姿的标定文件。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="431"/>
        <source>The simulated camera and detector make a lab&apos;s mistakes (%1).</source>
        <translation>模拟相机和检测器会犯实验室中的错误（%1）。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="445"/>
        <source>The simulated detector sees only the simulated camera&apos;s images: choose a detector server for this camera.</source>
        <translation>模拟检测器只能看到模拟相机的图像：请为此相机选择一个检测服务器。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="448"/>
        <source>Give the detector server&apos;s URL.</source>
        <translation>请填写检测服务器的 URL。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="209"/>
        <location filename="../widgets/settingsdialog.cpp" line="282"/>
        <source>Key variable</source>
        <translation>密钥环境变量</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="283"/>
        <source>Price per million prompt tokens</source>
        <translation>每百万提示 token 价格</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="284"/>
        <source>Price per million completion tokens</source>
        <translation>每百万补全 token 价格</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="286"/>
        <source>VLM endpoint</source>
        <translation>VLM 端点</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="292"/>
        <source>The system&apos;s language</source>
        <translation>系统语言</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="297"/>
        <source>empty: runs are not recorded</source>
        <translation>留空：不录制运行</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="298"/>
        <source>Language (at the next start)</source>
        <translation>语言（下次启动时生效）</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="299"/>
        <source>Your prompts</source>
        <translation>您的提示词</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="300"/>
        <source>Sessions</source>
        <translation>会话</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="301"/>
        <source>Interface and files</source>
        <translation>界面与文件</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="406"/>
        <source>Modules: %1.</source>
        <translation>模块：%1。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="413"/>
        <source>Give the UR5&apos;s address (127.0.0.1 for explorevlm-cli ur-emulator).</source>
        <translation>请填写 UR5 的地址（explorevlm-cli ur-emulator 为 127.0.0.1）。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="453"/>
        <source>VLM: %1 at %2, key %3.</source>
        <translation>VLM：%1，地址 %2，密钥 %3。</translation>
    </message>
    <message>
        <location filename="../widgets/settingsdialog.cpp" line="456"/>
        <source>VLM not usable yet: %1.</source>
        <translation>VLM 尚不可用：%1。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::StepEditor</name>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="49"/>
        <source>in</source>
        <translation>里面（in）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="50"/>
        <source>on</source>
        <translation>上面（on）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="52"/>
        <source>Why (the planner reads it at its next call)</source>
        <translation>原因（规划器在下次调用时读取）</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="56"/>
        <source>Primitive</source>
        <translation>基元</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="57"/>
        <source>Object</source>
        <translation>物体</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="58"/>
        <source>Relation</source>
        <translation>关系</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="59"/>
        <source>Target</source>
        <translation>目标物</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="60"/>
        <source>Note</source>
        <translation>备注</translation>
    </message>
    <message>
        <location filename="../widgets/approvalpanel.cpp" line="105"/>
        <source>The scene graph has no objects to act on.</source>
        <translation>场景图中没有可操作的物体。</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::VerdictQuestionPanel</name>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="16"/>
        <source>&amp;Yes, it worked</source>
        <translation>是，成功了(&amp;Y)</translation>
    </message>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="17"/>
        <source>&amp;No, it did not</source>
        <translation>否，没有成功(&amp;N)</translation>
    </message>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="18"/>
        <source>Not &amp;sure: look again</source>
        <translation>不确定：再看一次(&amp;S)</translation>
    </message>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="21"/>
        <source>The validator cannot tell</source>
        <translation>验证器无法判断</translation>
    </message>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="53"/>
        <source>Step %1: %2 The sub-goal: %3. Look at the robot and the scene, then answer.</source>
        <translation>第 %1 步：%2 子目标：%3。请查看机器人和场景后回答。</translation>
    </message>
    <message>
        <location filename="../widgets/verdictquestion.cpp" line="57"/>
        <source>Why the validator cannot tell, after %1 looks: %2</source>
        <translation>观察 %1 次后验证器仍无法判断的原因：%2</translation>
    </message>
</context>
<context>
    <name>evlm::widgets::WindowLayouts</name>
    <message>
        <location filename="../widgets/windowlayouts.cpp" line="79"/>
        <source>Save current layout as…</source>
        <translation>将当前布局另存为…</translation>
    </message>
    <message>
        <location filename="../widgets/windowlayouts.cpp" line="82"/>
        <source>Save layout</source>
        <translation>保存布局</translation>
    </message>
    <message>
        <location filename="../widgets/windowlayouts.cpp" line="82"/>
        <source>Name of this layout:</source>
        <translation>此布局的名称：</translation>
    </message>
    <message>
        <location filename="../widgets/windowlayouts.cpp" line="94"/>
        <source>Delete</source>
        <translation>删除</translation>
    </message>
    <message>
        <location filename="../widgets/windowlayouts.cpp" line="100"/>
        <source>Reset to the default layout</source>
        <translation>恢复默认布局</translation>
    </message>
</context>
<context>
    <name>main</name>
    <message>
        <location filename="../app/console/main.cpp" line="42"/>
        <source>ExploreVLM Console: watch and steer closed-loop robot task planning with vision-language models.</source>
        <translation>ExploreVLM 控制台：观察并引导基于视觉语言模型的闭环机器人任务规划。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="46"/>
        <source>Show this help and exit.</source>
        <translation>显示此帮助并退出。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="48"/>
        <source>Show the version.</source>
        <translation>显示版本。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="51"/>
        <source>User interface language: en or zh_CN (default: the system&apos;s language).</source>
        <translation>界面语言：en 或 zh_CN（默认：系统语言）。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="56"/>
        <source>Close the console after &lt;ms&gt; milliseconds (smoke tests).</source>
        <translation>在 &lt;ms&gt; 毫秒后关闭控制台（冒烟测试）。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="61"/>
        <source>Open this scene (a shipped scene&apos;s name such as task5_fruit_drawer, or a scene file) instead of the one in the settings.</source>
        <translation>打开此场景（内置场景名称，例如 task5_fruit_drawer，或场景文件），而不是设置中的场景。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="67"/>
        <source>Drive the UR5 at this address (127.0.0.1 for explorevlm-cli ur-emulator) instead of the robot in the settings.</source>
        <translation>驱动此地址的 UR5（explorevlm-cli ur-emulator 为 127.0.0.1），而不是设置中的机器人。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="73"/>
        <source>Added to the UR&apos;s ports, as the emulator&apos;s --port-offset (default 0).</source>
        <translation>加到 UR 的各端口上，与仿真器的 --port-offset 相同（默认 0）。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="195"/>
        <source>The simulated world could not start: %1. Run scripts/setup.sh to install what it needs.</source>
        <translation>仿真世界无法启动：%1。请运行 scripts/setup.sh 安装所需组件。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="202"/>
        <source>Running with the offline backends (geometric perception, symbolic planner, graph validator). To use GPT-4o, vLLM or Ollama, open File › Settings and choose a VLM for each module. Press Run (Ctrl+R) to start the scene&apos;s goal in approval mode.</source>
        <translation>正在使用离线后端（几何感知、符号规划器、图验证器）。如需使用 GPT-4o、vLLM 或 Ollama，请打开 文件 › 设置，为各模块选择 VLM。按“运行”（Ctrl+R）以批准模式开始执行场景目标。</translation>
    </message>
    <message>
        <location filename="../app/console/main.cpp" line="207"/>
        <source>Open settings</source>
        <translation>打开设置</translation>
    </message>
</context>
</TS>
