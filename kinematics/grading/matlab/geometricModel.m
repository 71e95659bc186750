classdef geometricModel < handle
    % The course's geometric model of a serial chain, written from the project's definitions
    % (DESIGN.md): iTj(q) = iTj_0 * Rz(q_j) for a revolute joint (jointType 0), iTj_0 * Tz(q_j)
    % for a prismatic one (jointType 1); bTk = bT1 * 1T2 * ... * (k-1)Tk. Metres, radians.
    properties
        iTj_0        % 4x4xn: frame j in frame j-1 when every q is 0
        iTj          % 4x4xn: frame j in frame j-1 at the current q
        jointType    % 1xn: 0 revolute about its own z, 1 prismatic along it
        jointNumber  % n
        q            % nx1: the current configuration
    end

    methods
        function self = geometricModel(iTj_0, jointType)
            if nargin < 2
                error('geometricModel:arguments', 'geometricModel(iTj_0, jointType)');
            end
            self.iTj_0 = iTj_0;
            self.iTj = iTj_0;
            self.jointType = jointType;
            self.jointNumber = numel(jointType);
            self.q = zeros(self.jointNumber, 1);
        end

        function updateDirectGeometry(self, q)
            % iTj(:,:,j) of every link at q.
            self.q = q;
            for j = 1:self.jointNumber
                motion = eye(4);
                if self.jointType(j) == 0
                    c = cos(q(j));
                    s = sin(q(j));
                    motion(1:2, 1:2) = [c -s; s c];
                else
                    motion(3, 4) = q(j);
                end
                self.iTj(:, :, j) = self.iTj_0(:, :, j) * motion;
            end
        end

        function bTk = getTransformWrtBase(self, k)
            % Pose of frame k in the base frame at the current q (k = 0 is the base).
            bTk = eye(4);
            for j = 1:k
                bTk = bTk * self.iTj(:, :, j);
            end
        end
    end
end
